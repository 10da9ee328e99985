//! Runs a command on the arm its model calls for: a compiled-in model's generated code, or
//! the equations derived at run time and compiled to machine code (or tapes), typed by the
//! joint count: exact sizes up to 12 joints, larger arms padded into 16, 20, 24 or 32, so
//! that the pipeline is built once per size class, not once per joint count. Padding costs
//! the integrator and the conversions the extra zeros (a 12-joint arm in 16: RK4 step 1.5x,
//! BENCHMARKS.md); each class costs the release build ~1 s (6 more classes: +6 s, 92 ->
//! 98 s), so the classes are fine-grained. Shared by `simulate` and `track`.

use super::args::CliError;
use super::progress::deriving_spinner;
use super::strategy::{self, Instead};
use super::target::Target;
use robot_model::{MAX_DOF, RuntimeModel, RuntimeModelError};
use robot_sim::Dynamics;
use robot_sim::models::{Planar2R, Planar2RParams, Planar3R, Planar3RParams};
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::Choice;
use robot_symbolic::model::Model;
use std::time::Instant;

/// How a run's equations of motion are evaluated, as printed and in summary.json's
/// `dynamics`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Equations {
    /// The generated code of a built-in model.
    CompiledIn,
    /// Derived from the model file when the command runs, compiled to machine code at load
    /// (or interpreted as tapes, see [`robot_model::Backend`]).
    DerivedAtRunTime,
}

impl Equations {
    /// "compiled in" or "derived at run time".
    pub fn label(self) -> &'static str {
        match self {
            Equations::CompiledIn => "compiled in",
            Equations::DerivedAtRunTime => "derived at run time",
        }
    }
}

/// An arm a command runs on.
pub trait Arm<const N: usize>: Dynamics<N> + Clone + Sync {
    /// Changes a parameter's value (no re-derivation).
    fn set_value(&mut self, name: &str, value: f64) -> Result<(), String>;
}

macro_rules! compiled_arm {
    ($arm:ty, $params:ty, $n:literal) => {
        impl Arm<$n> for $arm {
            fn set_value(&mut self, name: &str, value: f64) -> Result<(), String> {
                let mut values = self.params.to_array();
                let i = <$params>::NAMES
                    .iter()
                    .position(|n| *n == name)
                    .ok_or_else(|| format!("unknown parameter `{name}`"))?;
                values[i] = value;
                self.params = <$params>::from_array(values);
                Ok(())
            }
        }
    };
}
compiled_arm!(Planar2R, Planar2RParams, 2);
compiled_arm!(Planar3R, Planar3RParams, 3);

impl<const N: usize> Arm<N> for RuntimeModel<N> {
    fn set_value(&mut self, name: &str, value: f64) -> Result<(), String> {
        self.set_parameter(name, value).map_err(|e| e.to_string())
    }
}

/// A command's run, in the steps [`dispatch`] takes them.
pub trait Job {
    /// The settings typed by the joint count.
    type Prepared<const N: usize>;

    /// Checks and types the settings for `N` joints, before anything is printed or derived.
    fn prepare<const N: usize>(&self) -> Result<Self::Prepared<N>, CliError>;

    /// The first lines of output: before anything runs, and after the equations are
    /// chosen (at most about 0.15 s of the closed form under the automatic strategy, more
    /// only when it is asked for), so that a closed form refused prints nothing else.
    fn announce(&self, equations: Equations);

    /// Runs on `arm` and writes the outputs.
    fn execute<const N: usize, A: Arm<N>>(
        &self,
        arm: &A,
        prep: Self::Prepared<N>,
        equations: Equations,
    ) -> Result<(), CliError>;
}

/// Runs `job` on the arm of `target`.
pub fn dispatch<J: Job>(job: &J, target: &Target) -> Result<(), CliError> {
    let n = target.model.joints.len();
    macro_rules! runtime {
        ($($k:literal)*) => {
            match n {
                $(_ if n <= $k => {
                    let prep = job.prepare::<$k>()?;
                    let t0 = Instant::now();
                    let spinner = deriving_spinner();
                    let choice = choose(target);
                    if let Some(s) = spinner {
                        s.finish_and_clear();
                    }
                    let choice = choice?;
                    job.announce(Equations::DerivedAtRunTime);
                    let derived = t0.elapsed();
                    let arm = RuntimeModel::<$k>::padded_from_programs(&target.model, &choice.programs)
                        .map_err(|e: RuntimeModelError| {
                            CliError::input(format!("{}: {e}", target.model_file))
                        })?;
                    let note = strategy::note(&choice);
                    let compiled = t0.elapsed() - derived;
                    say!(
                        "equations derived in {:.0} ms and compiled to {} in {:.0} ms{note}",
                        derived.as_secs_f64() * 1e3,
                        arm.backend().label(),
                        compiled.as_secs_f64() * 1e3,
                    );
                    if let Some(why) = arm.jit_error() {
                        eprintln!("note: {why}; the equations run on the tapes (the same results, slower)");
                    }
                    job.execute(&arm, prep, Equations::DerivedAtRunTime)
                })*
                _ => Err(CliError::input(format!(
                    "{}: {n} joints: at most {MAX_DOF} supported",
                    target.model_file
                ))),
            }
        };
    }
    match target.compiled.map(|b| b.name) {
        Some(Planar2R::NAME) => {
            let prep = job.prepare::<2>()?;
            let params =
                Planar2RParams::from_array(param_array(Planar2RParams::NAMES, &target.model)?);
            job.announce(Equations::CompiledIn);
            job.execute(&Planar2R::new(params), prep, Equations::CompiledIn)
        }
        Some(Planar3R::NAME) => {
            let prep = job.prepare::<3>()?;
            let params =
                Planar3RParams::from_array(param_array(Planar3RParams::NAMES, &target.model)?);
            job.announce(Equations::CompiledIn);
            job.execute(&Planar3R::new(params), prep, Equations::CompiledIn)
        }
        _ => runtime!(1 2 3 4 5 6 7 8 9 10 11 12 16 20 24 32),
    }
}

/// The programs of `target` derived at run time under its strategy.
fn choose(target: &Target) -> Result<Choice, CliError> {
    strategy::choose(
        &target.model,
        &ParamMode::Symbolic,
        target.strategy,
        false,
        &target.model_file,
        Instead::OtherStrategies,
    )
}

/// Parameter values in a generated params struct's field order.
fn param_array<const P: usize>(names: [&str; P], model: &Model) -> Result<[f64; P], CliError> {
    let mut out = [0.0; P];
    for (o, name) in out.iter_mut().zip(names) {
        *o = model
            .parameter(name)
            .ok_or_else(|| CliError::input(format!("built-in model lacks parameter `{name}`")))?
            .value;
    }
    Ok(out)
}
