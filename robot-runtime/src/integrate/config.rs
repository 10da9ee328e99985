//! What a run needs besides the arm and the torque input, and its checks.

use nalgebra::SVector;
use thiserror::Error;

use super::IntegratorKind;
use crate::forward::FrictionModel;
use crate::stops::JointStops;

/// Bounds beyond which a run counts as blown up (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlowUpLimits {
    /// Largest allowed |q_k| (rad or m). Default 1e6.
    pub max_abs_q: f64,
    /// Largest allowed |qd_k| (rad/s or m/s). Default 1e6.
    pub max_abs_qd: f64,
    /// Energy bound as a multiple of `|T0| + |P0|`. Default 1e3.
    pub energy_factor: f64,
    /// Energy bound at least this (J). Default 1e6.
    pub energy_floor: f64,
}

impl Default for BlowUpLimits {
    fn default() -> Self {
        BlowUpLimits {
            max_abs_q: 1e6,
            max_abs_qd: 1e6,
            energy_factor: 1e3,
            energy_floor: 1e6,
        }
    }
}

/// Largest number of samples a run may have (memory guard: ~10^7 samples of a 6-joint arm
/// is already several GB).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Everything a run needs besides the arm and the torque input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig<const N: usize> {
    /// The scheme. Default `lecture-euler`.
    pub integrator: IntegratorKind,
    /// Step (fixed-step schemes) and sample interval (all schemes), s; > 0. Default 0.01.
    pub dt: f64,
    /// Simulated time, s; >= dt. Default 10.
    pub duration: f64,
    /// Initial joint positions. Default zero.
    pub q0: SVector<f64, N>,
    /// Initial joint velocities. Default zero.
    pub qd0: SVector<f64, N>,
    /// Friction law. Default the model's (exact Coulomb with sign(0) = 0).
    pub friction: FrictionModel,
    /// rk45: relative tolerance, > 0. Default 1e-6.
    pub rtol: f64,
    /// rk45: absolute tolerance, > 0. Default 1e-9.
    pub atol: f64,
    /// rk45: most steps (accepted + rejected) before giving up. Default 10^6.
    pub max_steps: usize,
    /// rk45: first step, s; `None` for the automatic guess. Default `None`.
    pub initial_step: Option<f64>,
    /// rk45: largest step, s; may be infinite. Default infinite.
    pub max_step: f64,
    /// rk45: safety factor of the step controller, in (0, 1). Default 0.9.
    pub safety: f64,
    /// rk45: smallest step change factor, in (0, 1). Default 0.2.
    pub min_factor: f64,
    /// rk45: largest step change factor, > 1. Default 10.
    pub max_factor: f64,
    /// Blow-up detection.
    pub limits: BlowUpLimits,
    /// Joint stops the run keeps every joint within (see [`crate::stops`]). Default none.
    pub stops: JointStops<N>,
}

impl<const N: usize> Default for SimConfig<N> {
    fn default() -> Self {
        SimConfig {
            integrator: IntegratorKind::LectureEuler,
            dt: 0.01,
            duration: 10.0,
            q0: SVector::zeros(),
            qd0: SVector::zeros(),
            friction: FrictionModel::Exact,
            rtol: 1e-6,
            atol: 1e-9,
            max_steps: 1_000_000,
            initial_step: None,
            max_step: f64::INFINITY,
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 10.0,
            limits: BlowUpLimits::default(),
            stops: JointStops::none(),
        }
    }
}

/// A configuration that cannot be run.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ConfigError {
    /// A number is NaN or infinite.
    #[error("{field} must be finite, got {value}")]
    NonFinite {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A number is out of its range.
    #[error("{field} must be {expected}, got {value}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// The allowed range, in words.
        expected: &'static str,
        /// Its value.
        value: f64,
    },
    /// The run would not reach the first step.
    #[error("duration {duration} s is shorter than one step dt = {dt} s")]
    DurationBelowStep {
        /// The duration.
        duration: f64,
        /// The step.
        dt: f64,
    },
    /// A joint's stops are not a range: NaN, `lower >= upper`, or an infinite stop on the
    /// wrong side.
    #[error("joint {joint}: stops [{lower}, {upper}] are not a range (lower < upper)")]
    BadStops {
        /// The joint (1-based).
        joint: usize,
        /// Its lower stop.
        lower: f64,
        /// Its upper stop.
        upper: f64,
    },
    /// A joint starts outside its stops.
    #[error("joint {joint} starts at {value}, outside its stops [{lower}, {upper}]")]
    OutsideStops {
        /// The joint (1-based).
        joint: usize,
        /// Its initial position.
        value: f64,
        /// Its lower stop.
        lower: f64,
        /// Its upper stop.
        upper: f64,
    },
    /// The run would need too much memory.
    #[error(
        "duration / dt = {ratio:.3e} samples is more than the limit of {limit}; use a larger dt \
         or a shorter duration"
    )]
    TooManySamples {
        /// duration / dt.
        ratio: f64,
        /// [`MAX_SAMPLES`].
        limit: usize,
    },
}

impl<const N: usize> SimConfig<N> {
    /// A configuration with the defaults for everything else.
    pub fn new(
        integrator: IntegratorKind,
        dt: f64,
        duration: f64,
        q0: SVector<f64, N>,
        qd0: SVector<f64, N>,
    ) -> Self {
        SimConfig {
            integrator,
            dt,
            duration,
            q0,
            qd0,
            ..SimConfig::default()
        }
    }

    /// These settings for an arm of `M` joints, starting at `q0`, `qd0`: a configuration made
    /// before the joint count is known (a `SimConfig<0>`, say) for the arm at hand. Joint
    /// stops are per joint: the result has none (set [`SimConfig::stops`] for `M` joints).
    pub fn with_initial_state<const M: usize>(
        &self,
        q0: SVector<f64, M>,
        qd0: SVector<f64, M>,
    ) -> SimConfig<M> {
        SimConfig {
            integrator: self.integrator,
            dt: self.dt,
            duration: self.duration,
            q0,
            qd0,
            friction: self.friction,
            rtol: self.rtol,
            atol: self.atol,
            max_steps: self.max_steps,
            initial_step: self.initial_step,
            max_step: self.max_step,
            safety: self.safety,
            min_factor: self.min_factor,
            max_factor: self.max_factor,
            limits: self.limits,
            stops: JointStops::none(),
        }
    }

    /// Checks every field; `simulate` calls this before running.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let finite = |field: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::NonFinite { field, value })
            }
        };
        let range = |field: &'static str, expected: &'static str, value: f64, ok: bool| {
            if ok {
                Ok(())
            } else {
                Err(ConfigError::OutOfRange {
                    field,
                    expected,
                    value,
                })
            }
        };
        finite("dt", self.dt)?;
        finite("duration", self.duration)?;
        range("dt", "> 0", self.dt, self.dt > 0.0)?;
        range("duration", "> 0", self.duration, self.duration > 0.0)?;
        for v in self.q0.iter() {
            finite("q0", *v)?;
        }
        for v in self.qd0.iter() {
            finite("qd0", *v)?;
        }
        let stops = &self.stops;
        for i in 0..N {
            let (lo, hi) = (stops.lower[i], stops.upper[i]);
            if lo.is_nan() || hi.is_nan() || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
                return Err(ConfigError::BadStops {
                    joint: i + 1,
                    lower: lo,
                    upper: hi,
                });
            }
            if lo >= hi {
                return Err(ConfigError::BadStops {
                    joint: i + 1,
                    lower: lo,
                    upper: hi,
                });
            }
            let q = self.q0[i];
            if q < lo || q > hi {
                return Err(ConfigError::OutsideStops {
                    joint: i + 1,
                    value: q,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        if let FrictionModel::Smooth { velocity_scale } = self.friction {
            finite("friction velocity_scale", velocity_scale)?;
            let ok = velocity_scale > 0.0;
            range("friction velocity_scale", "> 0", velocity_scale, ok)?;
        }
        let l = &self.limits;
        for (field, value) in [
            ("limits.max_abs_q", l.max_abs_q),
            ("limits.max_abs_qd", l.max_abs_qd),
            ("limits.energy_factor", l.energy_factor),
            ("limits.energy_floor", l.energy_floor),
        ] {
            range(field, "> 0 (may be infinite)", value, value > 0.0)?;
        }
        if self.integrator.is_adaptive() {
            finite("rtol", self.rtol)?;
            finite("atol", self.atol)?;
            range("rtol", "> 0", self.rtol, self.rtol > 0.0)?;
            range("atol", "> 0", self.atol, self.atol > 0.0)?;
            if let Some(h0) = self.initial_step {
                finite("initial_step", h0)?;
                range("initial_step", "> 0", h0, h0 > 0.0)?;
            }
            range("max_step", "> 0", self.max_step, self.max_step > 0.0)?;
            range(
                "safety",
                "in (0, 1)",
                self.safety,
                self.safety > 0.0 && self.safety < 1.0,
            )?;
            let ok = self.min_factor > 0.0 && self.min_factor < 1.0;
            range("min_factor", "in (0, 1)", self.min_factor, ok)?;
            let ok = self.max_factor > 1.0 && self.max_factor.is_finite();
            range("max_factor", "finite and > 1", self.max_factor, ok)?;
            let ok = self.max_steps > 0;
            range("max_steps", "> 0", self.max_steps as f64, ok)?;
        }
        let ratio = self.duration / self.dt;
        if ratio > MAX_SAMPLES as f64 {
            return Err(ConfigError::TooManySamples {
                ratio,
                limit: MAX_SAMPLES,
            });
        }
        if self.steps() == 0 {
            return Err(ConfigError::DurationBelowStep {
                duration: self.duration,
                dt: self.dt,
            });
        }
        Ok(())
    }

    /// Number of intervals `n` (samples are `0..=n`): `round(duration / dt)` when that ratio
    /// is within 1e-9 of an integer, else `floor(duration / dt)`. Meaningful only for a
    /// valid configuration.
    pub fn steps(&self) -> usize {
        let ratio = self.duration / self.dt;
        if !ratio.is_finite() || ratio <= 0.0 {
            return 0;
        }
        let nearest = ratio.round();
        let n = if (ratio - nearest).abs() <= 1e-9 {
            nearest
        } else {
            ratio.floor()
        };
        n.min(MAX_SAMPLES as f64) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_initial_state_keeps_every_other_setting() {
        let zero = SVector::<f64, 0>::zeros();
        let mut c = SimConfig::new(IntegratorKind::Rk45, 0.1, 2.0, zero, zero);
        c.friction = FrictionModel::StickSlip;
        c.rtol = 1e-3;
        c.max_steps = 7;
        c.initial_step = Some(1e-4);
        c.safety = 0.5;
        c.limits.max_abs_q = 3.0;
        let (q0, qd0) = (SVector::from([1.0, 2.0]), SVector::from([0.5, 0.0]));
        let d = c.with_initial_state(q0, qd0);
        assert_eq!((d.q0, d.qd0), (q0, qd0));
        assert_eq!(d.with_initial_state(zero, zero), c);
    }
}
