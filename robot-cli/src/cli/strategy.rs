//! `--strategy`: how the programs of a model are chosen, for every command that derives
//! them (`eval`, `simulate`, `track`, `derive --format program`).

use super::args::CliError;
use clap::ValueEnum;
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::{Budget, Choice, ChooseError, Strategy, choose_within};
use robot_symbolic::model::Model;

/// Values of `--strategy`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum StrategyArg {
    /// Per function the cheaper of the closed form and the recursion, the closed form only
    /// derived where it is cheap to (about 0.15 s of work at most).
    #[default]
    Auto,
    /// The recursive algorithms (Newton-Euler, composite rigid body, ...): linear in the
    /// joint count, for any arm.
    Recursive,
    /// The expanded closed form everywhere (refused when deriving it would take more than
    /// about 10 s).
    ClosedForm,
}

impl StrategyArg {
    /// The symbolic core's strategy.
    pub fn strategy(self) -> Strategy {
        match self {
            StrategyArg::Auto => Strategy::Auto,
            StrategyArg::Recursive => Strategy::Recursive,
            StrategyArg::ClosedForm => Strategy::ClosedForm,
        }
    }

    /// The flag as typed.
    pub fn flag(self) -> &'static str {
        match self {
            StrategyArg::Auto => "--strategy auto",
            StrategyArg::Recursive => "--strategy recursive",
            StrategyArg::ClosedForm => "--strategy closed-form",
        }
    }
}

/// What to say instead when a closed form asked for is refused.
#[derive(Clone, Copy, Debug)]
pub enum Instead {
    /// `eval`, `simulate`, `track`: the other strategies.
    OtherStrategies,
    /// `derive --format program`: those, or `--expand`.
    OrExpand,
}

/// The programs of `model` (its file shown as `shown`) under `strategy`. A closed form
/// asked for is refused when deriving it would cost more than [`Budget::EXPLICIT`],
/// unless `unlimited` (`derive --expand`).
pub fn choose(
    model: &Model,
    mode: &ParamMode,
    strategy: StrategyArg,
    unlimited: bool,
    shown: &str,
    instead: Instead,
) -> Result<Choice, CliError> {
    let budget = (!unlimited).then_some(Budget::EXPLICIT);
    choose_within(model, mode, strategy.strategy(), budget).map_err(|e| match e {
        ChooseError::Lower(e) => CliError::input(format!("{shown}: {e}")),
        ChooseError::TooLarge(why) => {
            let hint = match instead {
                Instead::OtherStrategies => {
                    "`--strategy recursive` (or `auto`) derives the recursion in milliseconds"
                }
                Instead::OrExpand => {
                    "`--strategy recursive` (or `auto`) prints the recursion, `--expand` derives the closed form anyway"
                }
            };
            CliError::input(format!(
                "{shown}: {}: {why}; {hint}",
                strategy.flag()
            ))
        }
    })
}

/// A note on how the automatic strategy chose, for the lines `simulate` and `track` print:
/// empty when it derived the closed form, else why not.
pub fn note(choice: &Choice) -> String {
    match &choice.declined {
        Some(why) => format!(
            " (recursive: the closed form would cost ~{} of work)",
            robot_symbolic::codegen::budget::duration(why.units)
        ),
        None => String::new(),
    }
}
