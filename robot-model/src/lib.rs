//! Arms whose model file is read at run time: the equations are derived when the program
//! runs, into the same SSA programs the `#[model]` macro turns into Rust
//! ([`robot_symbolic::codegen::program_for`]), and evaluated as machine code compiled at load
//! time ([`jit`], Cranelift; the `jit` feature, on by default) or by the
//! [`Tape`](robot_symbolic::codegen::Tape) interpreter (without the feature, or where the
//! host has no Cranelift back end). Both compute the same floating-point operations in the
//! same order, so they give the same bits, and the trajectories of the compiled-in arm.
//!
//! A [`RuntimeModel`] is immutable once built (a parameter changes through `&mut self`)
//! and `Sync`: threads share one model without a lock. The machine code keeps its values in
//! registers and its own stack frame and writes its outputs to the caller's stack; a tape
//! evaluates in a scratch buffer of the calling thread's own (thread-local), so that no call
//! allocates after a thread's first.
//!
//! ```
//! use robot_model::RuntimeModel;
//! use robot_runtime::Dynamics;
//! use robot_runtime::nalgebra::SVector;
//! use robot_symbolic::model::Model;
//!
//! let src = include_str!("../../models/planar_2r.toml");
//! let model = Model::parse(src, "planar_2r.toml").unwrap().model;
//! let mut arm = RuntimeModel::<2>::new(&model)?;
//! let g = arm.gravity(&SVector::zeros());
//! assert!((g[0] - 9.81 * (3.0 * 0.5 + 1.0 * 0.4)).abs() < 1e-12);
//! arm.set_parameter("g", 0.0)?;
//! assert_eq!(arm.gravity(&SVector::zeros()), SVector::<f64, 2>::zeros());
//! # Ok::<(), robot_model::RuntimeModelError>(())
//! ```

mod dynamics;
#[cfg(feature = "jit")]
pub mod jit;
mod kernel;
mod model;

pub use model::{Backend, RuntimeModel};

/// Largest number of joints the command line runs models loaded at run time with (`N` is
/// a compile-time constant: counts up to 12 have an instantiation each, larger arms are
/// padded into 16, 20, 24 or 32, see [`RuntimeModel::padded`]).
pub const MAX_DOF: usize = 32;

/// Why a run-time model could not be built or changed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RuntimeModelError {
    /// The model has another number of joints than the `RuntimeModel<N>` asked for.
    #[error("model `{model}` has {got} joints, not {expected}")]
    WrongDof {
        /// The model's name.
        model: String,
        /// `N`.
        expected: usize,
        /// The model's joint count.
        got: usize,
    },
    /// The symbolic derivation failed.
    #[error("model `{model}`: {message}")]
    Derivation {
        /// The model's name.
        model: String,
        /// The derivation's error.
        message: String,
    },
    /// A parameter name the model does not have, or a non-finite value.
    #[error("{0}")]
    Parameter(String),
}
