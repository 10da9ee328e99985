//! `robot-sim track`: move an arm along a joint-space trajectory under a controller, and
//! write how well it followed: the trajectory with the desired states and errors, plots of
//! tracking, error and torque, a GIF with the desired end-effector path beside the actual
//! one, and a summary.
//!
//! Model resolution, the compiled-in and run-time derived arms, progress, the rest of the
//! output conventions are `simulate`'s (the modules both share: `settings`, `target`,
//! `dispatch`, `progress`, `outputs`, `screen`); as there, every setting is checked before
//! anything runs or is written (exit code 2), and a run that fails writes nothing (exit
//! code 1).
//!
//! The steps, one module each: the flags (`args`), merged over the scenario and checked
//! (`plan`), the run under the controller (`run`), the files (`write`) and the screen
//! (`print`).

mod args;
mod default_move;
mod plan;
mod print;
mod run;
mod write;

pub use args::TrackArgs;

use super::args::CliError;
use super::dispatch::{Arm, Equations, Job, dispatch};
use plan::{Plan, Prepared};

/// Runs `track`.
pub fn run(a: &TrackArgs) -> Result<(), CliError> {
    let p = plan::plan(a)?;
    dispatch(&p, &p.target)
}

impl Job for Plan {
    type Prepared<const N: usize> = Prepared<N>;

    fn prepare<const N: usize>(&self) -> Result<Prepared<N>, CliError> {
        plan::prepare(self)
    }

    fn announce(&self, equations: Equations) {
        print::announce(self, equations);
    }

    fn execute<const N: usize, A: Arm<N>>(
        &self,
        arm: &A,
        prep: Prepared<N>,
        equations: Equations,
    ) -> Result<(), CliError> {
        // The controller's model: the arm with `--controller-set` on top (checked in `plan`).
        let mut controller = arm.clone();
        for (name, v) in &self.controller_changes {
            controller
                .set_value(name, *v)
                .map_err(|e| CliError::input(format!("{}: {e}", self.target.model_file)))?;
        }
        run::execute(arm, &controller, prep, self, equations)
    }
}
