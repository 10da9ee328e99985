//! Why a model does not lower into canonical expressions.

use crate::model::exact::TooLarge;
use crate::model::{EvalError, PExpr};

/// An error while lowering a model's expressions; the message names the joint (or gravity,
/// or the tool) and the quantity.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LowerError {
    /// A folded parameter's value is infinite or NaN.
    #[error("parameter `{name}` = {value} is not a finite number")]
    ParameterNotFinite {
        /// The parameter.
        name: String,
        /// Its value.
        value: f64,
    },
    /// A value to fold for a parameter the model does not have.
    #[error("unknown parameter `{name}`; the model has: {}", .known.join(", "))]
    UnknownFoldedParameter {
        /// The name given.
        name: String,
        /// The model's parameters, in file order.
        known: Vec<String>,
    },
    /// An exact constant over [`crate::model::exact::MAX_EXACT_DIGITS`] digits (the model
    /// file's check reports it with its position first; this catches values given
    /// otherwise, e.g. folded in).
    #[error("{0}")]
    TooLarge(TooLarge),
    /// A literal that is not a decimal number.
    #[error("`{0}` is not a decimal number")]
    NotDecimal(String),
    /// A name that is not a parameter.
    #[error("unknown parameter `{0}`")]
    UnknownParameter(String),
    /// A quotient (this expression) whose divisor is exactly zero.
    #[error("division by zero in `{0}`")]
    DivisionByZero(Box<PExpr>),
    /// The square root (this expression) of an exactly negative number.
    #[error("square root of a negative number in `{0}`")]
    NegativeSquareRoot(Box<PExpr>),
    /// The tangent (this expression) of an odd multiple of pi/2.
    #[error("tan of an odd multiple of pi/2 in `{0}`")]
    TangentPole(Box<PExpr>),
    /// A joint placed by a DH row in a model without a DH convention.
    #[error("joint {joint} ({name}): a DH row in a model with `dh = \"none\"`")]
    DhRowWithoutConvention {
        /// The joint, 1-based.
        joint: usize,
        /// Its name.
        name: String,
    },
    /// A joint axis component that is not a plain number.
    #[error("{0}")]
    AxisNotANumber(EvalError),
    /// A joint axis of zero (or no finite) length.
    #[error("the axis is not a nonzero vector")]
    ZeroAxis,
    /// An error in one quantity of a joint.
    #[error("joint {joint} ({name}): {quantity}: {source}")]
    InJoint {
        /// The joint, 1-based.
        joint: usize,
        /// Its name.
        name: String,
        /// The quantity (`alpha`, `origin.xyz`, `mass`, ...).
        quantity: &'static str,
        /// What is wrong with it.
        source: Box<LowerError>,
    },
    /// An error in the gravity vector.
    #[error("gravity: {0}")]
    InGravity(Box<LowerError>),
    /// An error in the tool frame.
    #[error("tool: {0}")]
    InTool(Box<LowerError>),
}
