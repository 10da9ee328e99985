//! Choosing each function's program: the closed form or the recursion, by operation count.

use super::recursive::kinematics::KinematicsPrograms;
use super::{Programs, program_for, recursive};
use crate::derive::{Arm, Equations, Method};
use crate::lowering::LowerError;
use crate::lowering::ParamMode;
use crate::model::{Joint, Model, PExpr, Placement};
use crate::symbols::Symbols;

/// How the programs are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Strategy {
    /// Per function, the cheaper of the closed form and the recursion; the closed form is
    /// only derived for arms small enough for it to pay (see [`closed_form_pays`]).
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
}

/// Largest arm whose closed form the automatic strategy derives. The expanded sums grow
/// roughly geometrically with the joint count (the PUMA 560's C has ~2,000 operations, a
/// 7-joint arm with full inertia tensors ~400,000) while the recursions grow linearly or
/// quadratically: past six joints the closed form never wins, and deriving it costs
/// seconds to minutes.
pub const CLOSED_FORM_MAX_DOF: usize = 6;

/// Whether the automatic strategy derives the closed form of this arm at all: at most
/// [`CLOSED_FORM_MAX_DOF`] joints, and at most three spatial ones (a twist that is not 0
/// or pi) when the inertia tensors are full, where the sums explode first.
pub fn closed_form_pays(model: &Model) -> bool {
    let n = model.joints.len();
    if n > CLOSED_FORM_MAX_DOF {
        return false;
    }
    let spatial = model.joints.iter().filter(|j| !twist_free(j)).count();
    let full_inertia = model.joints.iter().any(|j| {
        [(0, 1), (0, 2), (1, 2)]
            .iter()
            .any(|&(r, c)| !matches!(&j.inertia[r][c], PExpr::Num(s) if s == "0"))
    });
    n <= 3 || !(full_inertia && spatial > 3)
}

/// Whether a joint keeps the previous joint's axis direction when both are about z: a DH
/// row with `alpha = 0`, or a frame with no roll or pitch and an axis along z.
fn twist_free(j: &Joint) -> bool {
    let zero = |e: &PExpr| matches!(e, PExpr::Num(s) if s == "0");
    match &j.placement {
        Placement::Dh(row) => zero(&row.alpha),
        Placement::Frame(f) => {
            zero(&f.rpy[0]) && zero(&f.rpy[1]) && zero(&f.axis[0]) && zero(&f.axis[1])
        }
    }
}

/// Derives the programs of a model under a strategy.
pub fn choose(model: &Model, mode: &ParamMode, strategy: Strategy) -> Result<Choice, LowerError> {
    let arm = Arm::new(model, mode)?;
    let rec = || recursive::programs::programs(&arm);
    let closed = || {
        let eq = Equations::from_arm(&arm, Method::NewtonEuler);
        (program_for(&eq), eq)
    };
    Ok(match strategy {
        Strategy::Recursive => Choice {
            programs: rec(),
            closed_form: Vec::new(),
            equations: None,
            symbols: arm.symbols.clone(),
            kinematics: recursive::kinematics::programs(&arm),
        },
        Strategy::ClosedForm => {
            let (programs, eq) = closed();
            let closed_form = programs.named().map(|(n, _)| n).to_vec();
            Choice {
                programs,
                closed_form,
                equations: Some(eq),
                symbols: arm.symbols.clone(),
                kinematics: recursive::kinematics::programs(&arm),
            }
        }
        Strategy::Auto if !closed_form_pays(model) => Choice {
            programs: rec(),
            closed_form: Vec::new(),
            equations: None,
            symbols: arm.symbols.clone(),
            kinematics: recursive::kinematics::programs(&arm),
        },
        Strategy::Auto => {
            let (cf, eq) = closed();
            let mut programs = rec();
            let mut closed_form = Vec::new();
            for (name, p) in cf.named() {
                let slot = programs.get_mut(name).expect("same names");
                // Ties go to the closed form: it is the exact reference, printed by `derive`.
                if p.op_counts().total() <= slot.op_counts().total() {
                    *slot = p.clone();
                    closed_form.push(name);
                }
            }
            Choice {
                programs,
                closed_form,
                equations: Some(eq),
                symbols: arm.symbols.clone(),
                kinematics: recursive::kinematics::programs(&arm),
            }
        }
    })
}
