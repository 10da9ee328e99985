//! `robot-sim simulate`: run a model, write the trajectory, plots, animation and summary.
//!
//! Every setting is validated before anything runs or is written: bad input is a one-line
//! error naming the flag or the scenario file's line and column (exit code 2), and `--out`
//! is not even created; an output whose place in `--out` holds something robot-sim did not
//! write (a directory of the user's named `energy.png`) is an error then too, before the
//! run, with exit code 1 ([`super::staging`]). A run that fails while running (blow-up, forward dynamics without
//! an answer, a torque expression failing at some t, rk45 giving up) writes nothing
//! either: its error, with the time and step, goes to stderr and the exit code is 1.
//!
//! Built-in models (the files compiled in, recognised by name or by identical text) run on
//! the generated code; any other model file is derived when the command runs and evaluated
//! as machine code compiled at load ([`robot_model`]). Both give the same trajectory.
//!
//! The steps, one module each: the flags (`args`), merged over the scenario and checked
//! (`plan`), the run on the arm [`super::dispatch`] picks (`run`), what it says about the
//! run (`analysis`: rest, energy balance), the files (`write`) and the screen (`print`);
//! a grid of runs instead of one (`sweep`).

mod analysis;
mod args;
mod plan;
mod print;
mod run;
mod sweep;
mod write;

pub use args::SimulateArgs;

use super::args::CliError;
use super::dispatch::{Arm, Equations, Job, dispatch};
use plan::{Plan, Prepared};

/// Runs `simulate`.
pub fn run(a: &SimulateArgs) -> Result<(), CliError> {
    let p = plan::plan(a)?;
    dispatch(&p, &p.target)
}

impl Job for Plan {
    type Prepared<const N: usize> = Prepared<N>;

    fn prepare<const N: usize>(&self) -> Result<Prepared<N>, CliError> {
        plan::prepare(self)
    }

    fn announce(&self, equations: Equations) {
        say!(
            "model: {} ({}), {}",
            self.target.model.name,
            equations.label(),
            self.target.model_file
        );
        if let Some(d) = &self.description {
            say!("scenario: {d}");
        }
    }

    fn execute<const N: usize, A: Arm<N>>(
        &self,
        arm: &A,
        prep: Prepared<N>,
        equations: Equations,
    ) -> Result<(), CliError> {
        if self.sweep.is_empty() {
            run::execute(arm, prep, self, equations)
        } else {
            sweep::execute(arm, prep, self)
        }
    }
}
