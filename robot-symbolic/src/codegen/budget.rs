//! What the expanded closed form costs, found out by deriving it under a budget.
//!
//! The closed form's canonical sums grow with the joint count: roughly geometrically for a
//! spatial arm (each rotation between non-parallel axes multiplies the angle combinations,
//! and a constant angle that is not a multiple of pi/2, such as a URDF's `rpy="1.5708 0 0"`
//! or `-1.8`, joins the trigonometric basis and multiplies them again), polynomially for a
//! planar one, and with every centre of mass off an axis and every product of inertia. How
//! much they grow is decided by cancellations only the algebra sees (a twist of exactly
//! pi/2 has a cosine that *is* zero, parallel axes merge their angles, sin^2 + cos^2 = 1):
//! with six joints each, the PUMA 560 (four twists, full inertia tensors) has 1,330 terms in
//! M, the SO-100 arm (four constant angles, diagonal tensors) 2,396, and five joints of the
//! xArm7 (rolls of 1.5708, not pi/2) 112,927. A formula of the structure would have to redo
//! that algebra, so the cost is measured instead, exactly, by the algebra itself:
//!
//! 1. the mass matrix of the first k joints is derived for k = 1, 2, ..., n - 1 under a work
//!    meter ([`crate::expr::meter`]: units of term arithmetic, deterministic, proportional
//!    to time and memory). Each prefix's work W_k is exact, and once it is large enough to
//!    say something (at least [`PROJECT_FROM`] units) the growth W_k / W_{k-1} projects the
//!    work of all n joints, W_k (W_k / W_{k-1})^(n-k); the attempt stops as soon as the work
//!    done passes the budget, or that projection passes it by the budget's
//!    [`Budget::margin`];
//! 2. within it, the whole closed form is derived under the same meter, which abandons it
//!    the moment the budget runs out (a projection that errs on the low side wastes at
//!    most the budget, it never runs longer);
//! 3. the programs' lowering (or the printing) is charged before it starts, from the exact
//!    number of terms it would lower (print).
//!
//! The recursions, by contrast, are linear in the joint count and are never budgeted.

use super::{Programs, program_for};
use crate::derive::{Arm, Equations, Method, newton_euler};
use crate::expr::Expr;
use crate::expr::meter::metered;

/// Units of work ([`crate::expr::meter`]) per second, roughly, on one core of the project's
/// 2-core machine (measured from 0.3 to 1.3 microseconds a unit over the repository's arms
/// and example-robot-data's; more for long angle combinations and large rationals).
pub const UNITS_PER_SECOND: u64 = 1_000_000;

/// How much a closed form may cost, and how far a projection is trusted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Most work, in units (hard: the derivation is abandoned when it runs out).
    pub units: u64,
    /// A projection refuses the closed form when it passes `units` this many times.
    pub margin: f64,
}

impl Budget {
    /// What the automatic strategy spends on the closed form at most, about 0.15 s. Over
    /// the repository's arms and the 210 chains of example-robot-data, the closed forms
    /// that win a function cost 500 to 150,000 units (the planar arms and the legs 1e3 to
    /// 1e4, the UR arms 5e4, where C has 1,098 operations against the recursion's 2,630,
    /// Centauro's legs 1.5e5); past that they win nothing (Romeo's legs, 2.8e5) or next to
    /// nothing (the PUMA 560, 2.4e5: 39 operations of g), so more budget would only be
    /// spent in vain, and at worst (1.5 microseconds a unit) this is 0.2 s of a second.
    /// Projections are taken as they are: a closed form wrongly declined at this size
    /// would have lost to the recursion nearly everywhere.
    pub const AUTO: Budget = Budget {
        units: 150_000,
        margin: 1.0,
    };

    /// What a closed form asked for explicitly (`derive`'s text, LaTeX and JSON,
    /// `--strategy closed-form`) may cost before it is refused, about 10 s. A projection
    /// refuses it only past ten times that: the projections are right to within a factor
    /// of seven over the arms measured (a joint that keeps its predecessor's axis grows the
    /// work less than the others), and the hard limit stops what they miss.
    pub const EXPLICIT: Budget = Budget {
        units: 10_000_000,
        margin: 10.0,
    };
}

/// Units charged for each term lowered into a program (lowering a term takes about as long
/// as five units of derivation: grouping, factoring, hash-consing its nodes).
pub const LOWERING_UNITS_PER_TERM: u64 = 5;

/// Units charged for each term printed (formatting it takes about as long as three units).
pub const PRINTING_UNITS_PER_TERM: u64 = 3;

/// Work of a prefix's mass matrix from which its growth is trusted for a projection: the
/// first joints' growth says little (a planar arm's first ratios are 5, then ever smaller).
pub const PROJECT_FROM: u64 = 10_000;

/// What the closed form is wanted for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Product {
    /// The equations and the programs lowered from them (`choose`).
    Programs,
    /// The equations, to print them (`derive`'s text, LaTeX, JSON).
    Equations,
}

impl Product {
    /// The whole derivation's work over that of the mass matrix, on the low side: the
    /// equations cost 1.7 to 2 times M, with the programs 4.2 to 5.1 times.
    fn over_mass_matrix(self) -> f64 {
        match self {
            Product::Programs => 4.0,
            Product::Equations => 1.5,
        }
    }
}

/// How the cost of a closed form that was refused is known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Basis {
    /// Projected from the mass matrix of the first `joints` joints, whose work grew by
    /// `growth` with its last joint.
    Projected {
        /// Joints of the prefix the projection starts from.
        joints: usize,
        /// W_k / W_{k-1} of that prefix.
        growth: f64,
    },
    /// The derivation ran out of budget (the work is at least the budget).
    RanOut,
    /// The derivation was done; the lowering (or printing) it would need was counted.
    Counted,
}

/// A closed form that would cost more than allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", self.describe())]
pub struct TooLarge {
    /// Joints of the arm.
    pub dof: usize,
    /// Estimated work, in units ([`UNITS_PER_SECOND`]); at least `limit`.
    pub units: u64,
    /// The limit it passes.
    pub limit: u64,
    /// How `units` is known.
    pub basis: Basis,
    /// Work spent finding out, in units (at most about `limit`).
    pub spent: u64,
}

impl TooLarge {
    fn describe(&self) -> String {
        let how = match self.basis {
            Basis::Projected { joints, growth } => format!(
                "projected from the mass matrix of its first {joints} of {} joints, whose work grew {growth:.1}-fold with the last of them",
                self.dof
            ),
            Basis::RanOut => "deriving it ran past that before it was abandoned".to_owned(),
            Basis::Counted => "counted from its derived terms".to_owned(),
        };
        let at_least = if self.basis == Basis::RanOut {
            "more than "
        } else {
            "about "
        };
        format!(
            "the expanded closed form would take {at_least}{} units of work ({}{} on one core, and memory in proportion), over the limit of {} ({}); {how}",
            sci(self.units),
            if self.basis == Basis::RanOut {
                "over "
            } else {
                "~"
            },
            duration(self.units),
            sci(self.limit),
            duration(self.limit)
        )
    }
}

/// `1.2e7`, or the plain number below 10,000.
fn sci(units: u64) -> String {
    if units < 10_000 {
        return units.to_string();
    }
    let e = (units as f64).log10().floor() as i32;
    let m = units as f64 / 10f64.powi(e);
    format!("{m:.1}e{e}")
}

/// A rough duration of that much work: `0.15 s`, `2.7 s`, `12 s`, `4 min`, `3 h`, `2 days`,
/// `5 years`.
pub fn duration(units: u64) -> String {
    let s = units as f64 / UNITS_PER_SECOND as f64;
    match s {
        s if s < 0.005 => "<0.01 s".to_owned(),
        s if s < 1.0 => format!("{} s", (s * 100.0).round() / 100.0),
        s if s < 10.0 => format!("{} s", (s * 10.0).round() / 10.0),
        s if s < 120.0 => format!("{s:.0} s"),
        s if s < 7_200.0 => format!("{:.0} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.0} h", s / 3_600.0),
        s if s < 3.2e7 => format!("{:.0} days", s / 86_400.0),
        s if s < 3.2e9 => format!("{:.0} years", s / 3.156e7),
        _ => "centuries".to_owned(),
    }
}

/// A closed form derived within its budget.
#[derive(Clone, Debug)]
pub struct ClosedForm {
    /// The equations.
    pub equations: Equations,
    /// Their programs, for [`Product::Programs`].
    pub programs: Option<Programs>,
    /// Work spent, in units (the projection's prefixes included, the lowering or printing
    /// counted, not measured); 0 when derived without a limit.
    pub units: u64,
}

/// Terms of the expressions `program_for` lowers: M, V, g and F four times (their own
/// programs, `terms`, inverse and forward dynamics), C, the energies and the kinematics once.
fn lowered_terms(eq: &Equations) -> u64 {
    let count = |es: &mut dyn Iterator<Item = &Expr>| es.map(|e| e.term_count() as u64).sum();
    let fourfold: u64 = count(
        &mut eq
            .mass_matrix
            .iter()
            .flatten()
            .chain(&eq.other_effects)
            .chain(&eq.gravity)
            .chain(&eq.friction),
    );
    let once: u64 = count(
        &mut eq
            .coriolis
            .iter()
            .flatten()
            .chain([&eq.kinetic_energy, &eq.potential_energy])
            .chain(eq.joint_positions.iter().flatten())
            .chain(eq.end_effector_rotation.iter().flatten())
            .chain(&eq.end_effector_position),
    );
    4 * fourfold + once
}

/// Terms the printouts print: M's upper half, V, g, F.
fn printed_terms(eq: &Equations) -> u64 {
    let m: usize = (0..eq.dof())
        .map(|i| {
            eq.mass_matrix[i][i..]
                .iter()
                .map(Expr::term_count)
                .sum::<usize>()
        })
        .sum();
    let rest: usize = eq
        .other_effects
        .iter()
        .chain(&eq.gravity)
        .chain(&eq.friction)
        .map(Expr::term_count)
        .sum();
    (m + rest) as u64
}

/// Projects the work of the whole mass matrix from its prefixes' (step 1 of the module
/// documentation): `Err` as soon as the work done passes the budget or the projection
/// (times what the rest of the derivation costs over M, [`Product::over_mass_matrix`])
/// passes it by its margin; `Ok(work done)` otherwise.
fn project(arm: &Arm, product: Product, budget: Budget) -> Result<u64, TooLarge> {
    let limit = budget.units;
    let n = arm.dof();
    let mut used = 0u64;
    let mut previous: Option<u64> = None;
    for k in 1..n {
        let mut prefix = arm.clone();
        prefix.joints.truncate(k);
        prefix.frames.truncate(k);
        let r = metered(limit - used, || newton_euler::mass_matrix(&prefix));
        used = used.saturating_add(r.used);
        if r.result.is_none() {
            return Err(TooLarge {
                dof: n,
                units: used,
                limit,
                basis: Basis::RanOut,
                spent: used,
            });
        }
        if let Some(w) = previous.filter(|_| r.used >= PROJECT_FROM) {
            let growth = (r.used as f64 / w.max(1) as f64).max(1.0);
            let whole = r.used as f64 * growth.powi((n - k) as i32) * product.over_mass_matrix()
                + used as f64;
            if whole > limit as f64 * budget.margin {
                return Err(TooLarge {
                    dof: n,
                    units: whole.min(u64::MAX as f64) as u64,
                    limit,
                    basis: Basis::Projected { joints: k, growth },
                    spent: used,
                });
            }
        }
        previous = Some(r.used);
    }
    Ok(used)
}

/// Derives the closed form of `arm` (by `method`) for `product` within `budget` (`None`:
/// whatever it costs), or says why not (see the module documentation).
pub fn closed_form_within(
    arm: &Arm,
    method: Method,
    product: Product,
    budget: Option<Budget>,
) -> Result<ClosedForm, TooLarge> {
    let Some(budget) = budget else {
        let equations = Equations::from_arm(arm, method);
        let programs = (product == Product::Programs).then(|| program_for(&equations));
        return Ok(ClosedForm {
            equations,
            programs,
            units: 0,
        });
    };
    let (n, limit) = (arm.dof(), budget.units);
    let mut used = project(arm, product, budget)?;
    let r = metered(limit - used, || Equations::from_arm(arm, method));
    used = used.saturating_add(r.used);
    let Some(equations) = r.result else {
        return Err(TooLarge {
            dof: n,
            units: used,
            limit,
            basis: Basis::RanOut,
            spent: used,
        });
    };
    let after = match product {
        Product::Programs => lowered_terms(&equations) * LOWERING_UNITS_PER_TERM,
        Product::Equations => printed_terms(&equations) * PRINTING_UNITS_PER_TERM,
    };
    if used.saturating_add(after) > limit {
        return Err(TooLarge {
            dof: n,
            units: used.saturating_add(after),
            limit,
            basis: Basis::Counted,
            spent: used,
        });
    }
    used += after;
    let programs = (product == Product::Programs).then(|| program_for(&equations));
    Ok(ClosedForm {
        equations,
        programs,
        units: used,
    })
}
