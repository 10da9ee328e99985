//! The integration schemes by name: what a run is integrated with, shared by the
//! integrators ([`crate::integrate`]) and the trajectories that record it
//! ([`crate::trajectory`]), so that neither module needs the other for it.

use std::fmt;
use std::str::FromStr;

use thiserror::Error;

/// The integration scheme.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum IntegratorKind {
    /// The script's scheme (`lecture-euler`), the default.
    #[default]
    LectureEuler,
    /// Explicit Euler (`euler`).
    Euler,
    /// Semi-implicit (symplectic) Euler (`semi-implicit`).
    SemiImplicit,
    /// Classic fourth-order Runge-Kutta (`rk4`).
    Rk4,
    /// Adaptive Dormand-Prince 5(4) (`rk45`).
    Rk45,
}

impl IntegratorKind {
    /// All schemes, in the order of their names in [`IntegratorKind::NAMES`].
    pub const ALL: [IntegratorKind; 5] = [
        IntegratorKind::LectureEuler,
        IntegratorKind::Euler,
        IntegratorKind::SemiImplicit,
        IntegratorKind::Rk4,
        IntegratorKind::Rk45,
    ];

    /// The names accepted by `FromStr`.
    pub const NAMES: [&'static str; 5] = ["lecture-euler", "euler", "semi-implicit", "rk4", "rk45"];

    /// The scheme's name, as parsed and displayed.
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::LectureEuler => "lecture-euler",
            IntegratorKind::Euler => "euler",
            IntegratorKind::SemiImplicit => "semi-implicit",
            IntegratorKind::Rk4 => "rk4",
            IntegratorKind::Rk45 => "rk45",
        }
    }

    /// True for the scheme with error control.
    pub fn is_adaptive(self) -> bool {
        self == IntegratorKind::Rk45
    }
}

impl fmt::Display for IntegratorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// An integrator name that is not one of [`IntegratorKind::NAMES`].
#[derive(Clone, Debug, Error, PartialEq, Eq)]
#[error("unknown integrator `{name}`; valid: lecture-euler, euler, semi-implicit, rk4, rk45")]
pub struct UnknownIntegrator {
    /// The name given.
    pub name: String,
}

impl FromStr for IntegratorKind {
    type Err = UnknownIntegrator;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        IntegratorKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownIntegrator { name: s.to_owned() })
    }
}
