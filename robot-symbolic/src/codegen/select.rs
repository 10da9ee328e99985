//! Choosing each function's program: the closed form or the recursion, by operation count,
//! the closed form only where its cost, measured under a budget ([`super::budget`]), allows.

use super::budget::{Budget, Product, TooLarge, closed_form_within};
use super::recursive::kinematics::KinematicsPrograms;
use super::{Programs, recursive};
use crate::derive::{Arm, Equations, Method};
use crate::lowering::LowerError;
use crate::lowering::ParamMode;
use crate::model::Model;
use crate::symbols::Symbols;

/// How the programs are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Strategy {
    /// Per function, the cheaper of the closed form and the recursion; the closed form is
    /// only derived while it costs at most [`Budget::AUTO`] (see [`super::budget`]: a budgeted
    /// derivation, abandoned early when the growth of its first joints projects past it).
    #[default]
    Auto,
    /// The expanded closed forms (exact canonical sums), whatever their size.
    ClosedForm,
    /// The recursive algorithms.
    Recursive,
}

/// A strategy name [`Strategy`]'s `FromStr` does not know.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown strategy `{0}`; valid: auto, closed-form, recursive")]
pub struct UnknownStrategy(pub String);

impl std::str::FromStr for Strategy {
    type Err = UnknownStrategy;

    fn from_str(s: &str) -> Result<Self, UnknownStrategy> {
        match s {
            "auto" => Ok(Strategy::Auto),
            "closed-form" => Ok(Strategy::ClosedForm),
            "recursive" => Ok(Strategy::Recursive),
            _ => Err(UnknownStrategy(s.to_owned())),
        }
    }
}

/// The chosen programs, and where each came from.
#[derive(Clone, Debug)]
pub struct Choice {
    /// The programs.
    pub programs: Programs,
    /// Names of the functions whose program is the closed form (the rest are recursive).
    pub closed_form: Vec<&'static str>,
    /// The closed-form equations, when they were derived.
    pub equations: Option<Equations>,
    /// The symbols of the derivation (parameters, folded values, joints).
    pub symbols: Symbols,
    /// Link poses, the Jacobian and `Jdot qd` (the recursion in every case).
    pub kinematics: KinematicsPrograms,
    /// Work the closed form took, in units of [`crate::expr::meter`] (0 when not derived or
    /// derived without a limit).
    pub closed_form_units: u64,
    /// Why [`Strategy::Auto`] did not derive the closed form (its estimated cost).
    pub declined: Option<TooLarge>,
}

/// Why [`choose_within`] gave no programs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ChooseError {
    /// The model does not lower (a parameter without a value, ...).
    #[error(transparent)]
    Lower(#[from] LowerError),
    /// The closed form asked for would cost more than the limit.
    #[error(transparent)]
    TooLarge(#[from] TooLarge),
}

/// Derives the programs of a model under a strategy: [`Strategy::Auto`] spends at most
/// [`Budget::AUTO`] on the closed form, [`Strategy::ClosedForm`] derives it whatever it
/// costs (see [`choose_within`] for a limit).
pub fn choose(model: &Model, mode: &ParamMode, strategy: Strategy) -> Result<Choice, LowerError> {
    choose_within(model, mode, strategy, None).map_err(|e| match e {
        ChooseError::Lower(e) => e,
        ChooseError::TooLarge(_) => unreachable!("no limit on a closed form asked for"),
    })
}

/// [`choose`], with [`Strategy::ClosedForm`] refused (before it is derived, as far as
/// [`closed_form_within`] can tell) when it would cost more than `budget` (`None`: no
/// limit). [`Strategy::Auto`] always has [`Budget::AUTO`].
pub fn choose_within(
    model: &Model,
    mode: &ParamMode,
    strategy: Strategy,
    budget: Option<Budget>,
) -> Result<Choice, ChooseError> {
    let arm = Arm::new(model, mode)?;
    let recursion = |declined: Option<TooLarge>| Choice {
        programs: recursive::programs::programs(&arm),
        closed_form: Vec::new(),
        equations: None,
        symbols: arm.symbols.clone(),
        kinematics: recursive::kinematics::programs(&arm),
        closed_form_units: 0,
        declined,
    };
    let closed = |b| closed_form_within(&arm, Method::NewtonEuler, Product::Programs, b);
    Ok(match strategy {
        Strategy::Recursive => recursion(None),
        Strategy::ClosedForm => {
            let cf = closed(budget)?;
            let programs = cf.programs.expect("asked for");
            let closed_form = programs.named().map(|(n, _)| n).to_vec();
            Choice {
                programs,
                closed_form,
                equations: Some(cf.equations),
                symbols: arm.symbols.clone(),
                kinematics: recursive::kinematics::programs(&arm),
                closed_form_units: cf.units,
                declined: None,
            }
        }
        Strategy::Auto => match closed(Some(Budget::AUTO)) {
            Err(too_large) => recursion(Some(too_large)),
            Ok(cf) => {
                let mut choice = recursion(None);
                for (name, p) in cf.programs.expect("asked for").named() {
                    let slot = choice.programs.get_mut(name).expect("same names");
                    // Ties go to the closed form: it is the exact reference, printed by `derive`.
                    if p.op_counts().total() <= slot.op_counts().total() {
                        *slot = p.clone();
                        choice.closed_form.push(name);
                    }
                }
                choice.equations = Some(cf.equations);
                choice.closed_form_units = cf.units;
                choice
            }
        },
    })
}
