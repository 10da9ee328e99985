//! Arms whose model file is read at run time: the equations are derived when the program
//! runs and evaluated through interpreted [`Tape`]s instead of generated code.
//!
//! The tapes come from the same SSA programs the `#[model]` macro turns into Rust
//! ([`robot_symbolic::codegen::program_for`]), so a run-time model computes the same
//! floating-point operations as the compiled one and gives the same trajectories.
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

use std::sync::Mutex;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::recursive::kinematics;
use robot_symbolic::codegen::{Program, Programs, Strategy, Tape, choose};
use robot_symbolic::derive::Arm;
use robot_symbolic::model::Model;

use robot_runtime::{Dynamics, DynamicsError, Kinematics, Terms};

/// Largest number of joints the command line runs models loaded at run time with (`N` is
/// a compile-time constant: counts up to 8 have an instantiation each, larger arms are
/// padded into 16 or 32, see [`RuntimeModel::padded`]).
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

/// One compiled program with its own buffers. The `Dynamics` methods take `&self`: the
/// buffers sit behind a mutex that a call only ever tries to take, so that a model is
/// `Sync` and never blocks. The first caller (a single thread: every call) evaluates in
/// place without allocating; a call that finds them in use (another thread sharing the
/// model) evaluates in buffers of its own, started from `prefilled`.
#[derive(Debug)]
struct Kernel {
    tape: Tape,
    /// Input index of each tape parameter in the model's parameter list.
    param_index: Vec<usize>,
    /// The scratch with the parameter stage evaluated (the state stage overwrites the rest).
    prefilled: Vec<f64>,
    buffers: Mutex<Buffers>,
}

#[derive(Debug, Clone)]
struct Buffers {
    scratch: Vec<f64>,
    out: Vec<f64>,
}

impl Clone for Kernel {
    fn clone(&self) -> Self {
        Kernel {
            tape: self.tape.clone(),
            param_index: self.param_index.clone(),
            prefilled: self.prefilled.clone(),
            buffers: Mutex::new(Buffers {
                scratch: self.prefilled.clone(),
                out: vec![0.0; self.tape.output_len()],
            }),
        }
    }
}

impl Kernel {
    fn new(program: &Program, names: &[String]) -> Result<Self, RuntimeModelError> {
        let tape = program.tape();
        let param_index = tape
            .params()
            .iter()
            .map(|p| {
                names.iter().position(|n| n == p).ok_or_else(|| {
                    RuntimeModelError::Parameter(format!(
                        "the equations use unknown parameter `{p}`"
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let buffers = Mutex::new(Buffers {
            scratch: vec![0.0; tape.scratch_len()],
            out: vec![0.0; tape.output_len()],
        });
        Ok(Kernel {
            prefilled: vec![0.0; tape.scratch_len()],
            tape,
            param_index,
            buffers,
        })
    }

    /// Recomputes the parameter-only prefix of the tape (once per parameter change).
    fn set_params(&mut self, values: &[f64]) {
        let params: Vec<f64> = self.param_index.iter().map(|&i| values[i]).collect();
        self.tape.eval_params(&params, &mut self.prefilled);
        // `&mut self`: nobody holds the buffers; a poisoned lock only means a panic while
        // reading outputs, and the buffers are rewritten here anyway.
        let b = self
            .buffers
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        b.scratch.copy_from_slice(&self.prefilled);
    }

    /// Evaluates the tape at a state (`q`, `qd` and `u` of the joints in use) and hands its
    /// outputs to `read`.
    #[inline]
    fn eval<R>(&self, q: &[f64], qd: &[f64], u: &[f64], read: impl FnOnce(&[f64]) -> R) -> R {
        if let Ok(mut guard) = self.buffers.try_lock() {
            let Buffers { scratch, out } = &mut *guard;
            self.tape.eval_state(q, qd, u, out, scratch);
            return read(out);
        }
        let mut scratch = self.prefilled.clone();
        let mut out = vec![0.0; self.tape.output_len()];
        self.tape.eval_state(q, qd, u, &mut out, &mut scratch);
        read(&out)
    }
}

#[derive(Debug, Clone)]
struct Kernels {
    mass_matrix: Kernel,
    other_effects: Kernel,
    coriolis_matrix: Kernel,
    gravity: Kernel,
    friction: Kernel,
    friction_coefficients: Kernel,
    terms: Kernel,
    kinetic_energy: Kernel,
    potential_energy: Kernel,
    joint_positions: Kernel,
    inverse_dynamics: Kernel,
    forward_dynamics: Kernel,
    link_poses: Kernel,
    end_effector_pose: Kernel,
    jacobian: Kernel,
    jacobian_dot_qd: Kernel,
}

impl Kernels {
    fn all_mut(&mut self) -> [&mut Kernel; 16] {
        [
            &mut self.mass_matrix,
            &mut self.other_effects,
            &mut self.coriolis_matrix,
            &mut self.gravity,
            &mut self.friction,
            &mut self.friction_coefficients,
            &mut self.terms,
            &mut self.kinetic_energy,
            &mut self.potential_energy,
            &mut self.joint_positions,
            &mut self.inverse_dynamics,
            &mut self.forward_dynamics,
            &mut self.link_poses,
            &mut self.end_effector_pose,
            &mut self.jacobian,
            &mut self.jacobian_dot_qd,
        ]
    }
}

/// An `N`-joint arm derived from a model file at run time, implementing [`Dynamics`]
/// through interpreted tapes.
///
/// `Send` and `Sync`: threads may share one model (a thread that finds a tape's buffers in
/// use evaluates in buffers of its own, which allocates); a clone per thread is the fast
/// way. [`RuntimeModel::padded`] fits an arm of fewer joints into a larger `N`.
#[derive(Debug, Clone)]
pub struct RuntimeModel<const N: usize> {
    name: String,
    joint_names: Vec<String>,
    param_names: Vec<String>,
    param_values: Vec<f64>,
    kernels: Kernels,
    /// Joints of the model (`N` unless padded, see [`RuntimeModel::padded`]).
    dof: usize,
    /// Viscous and Coulomb coefficients: parameters only, so computed once.
    coefficients: (SVector<f64, N>, SVector<f64, N>),
}

impl<const N: usize> RuntimeModel<N> {
    /// Builds the programs of `model` (symbolic parameters; per function the cheaper of the
    /// closed form and the recursion, the recursion alone for large arms) and compiles
    /// them into tapes; the parameters take the model's current values.
    pub fn new(model: &Model) -> Result<Self, RuntimeModelError> {
        Self::with_strategy(model, Strategy::Auto)
    }

    /// An arm of at most `N` joints in an `N`-joint interface: the joints beyond the
    /// model's are decoupled, of unit inertia, unactuated, and stay at rest
    /// ([`Dynamics::dof`] tells how many are real). One pipeline instantiated for, say,
    /// `N = 32` then runs every arm of 9 to 32 joints.
    pub fn padded(model: &Model) -> Result<Self, RuntimeModelError> {
        Self::check_padded(model)?;
        let choice = choose(model, &ParamMode::Symbolic, Strategy::Auto).map_err(|e| {
            RuntimeModelError::Derivation {
                model: model.name.clone(),
                message: e.to_string(),
            }
        })?;
        Self::compile(model, &choice.programs)
    }

    /// [`RuntimeModel::padded`] from programs built from `model` with
    /// [`ParamMode::Symbolic`] (e.g. by [`robot_symbolic::codegen::choose_within`]).
    pub fn padded_from_programs(model: &Model, ps: &Programs) -> Result<Self, RuntimeModelError> {
        Self::check_padded(model)?;
        if ps.mass_matrix.dof() != model.joints.len() {
            return Err(RuntimeModelError::WrongDof {
                model: model.name.clone(),
                expected: model.joints.len(),
                got: ps.mass_matrix.dof(),
            });
        }
        Self::compile(model, ps)
    }

    /// Whether `model` fits into `N` joints (padded).
    fn check_padded(model: &Model) -> Result<(), RuntimeModelError> {
        let n = model.joints.len();
        if n == 0 || n > N {
            return Err(RuntimeModelError::WrongDof {
                model: model.name.clone(),
                expected: N,
                got: n,
            });
        }
        Ok(())
    }

    /// [`RuntimeModel::new`] with a chosen [`Strategy`].
    pub fn with_strategy(model: &Model, strategy: Strategy) -> Result<Self, RuntimeModelError> {
        if model.joints.len() != N {
            return Err(RuntimeModelError::WrongDof {
                model: model.name.clone(),
                expected: N,
                got: model.joints.len(),
            });
        }
        let choice = choose(model, &ParamMode::Symbolic, strategy).map_err(|e| {
            RuntimeModelError::Derivation {
                model: model.name.clone(),
                message: e.to_string(),
            }
        })?;
        Self::from_programs(model, &choice.programs)
    }

    /// Compiles programs built from `model` with [`ParamMode::Symbolic`].
    pub fn from_programs(model: &Model, ps: &Programs) -> Result<Self, RuntimeModelError> {
        if ps.mass_matrix.dof() != N {
            return Err(RuntimeModelError::WrongDof {
                model: model.name.clone(),
                expected: N,
                got: ps.mass_matrix.dof(),
            });
        }
        Self::compile(model, ps)
    }

    fn compile(model: &Model, ps: &Programs) -> Result<Self, RuntimeModelError> {
        let derivation = |e: robot_symbolic::LowerError| RuntimeModelError::Derivation {
            model: model.name.clone(),
            message: e.to_string(),
        };
        let arm = Arm::new(model, &ParamMode::Symbolic).map_err(derivation)?;
        let kin = kinematics::programs(&arm);
        let names: Vec<String> = model.parameters.iter().map(|p| p.name.clone()).collect();
        let values: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
        let k = |p: &Program| Kernel::new(p, &names);
        let kernels = Kernels {
            mass_matrix: k(&ps.mass_matrix)?,
            other_effects: k(&ps.other_effects)?,
            coriolis_matrix: k(&ps.coriolis_matrix)?,
            gravity: k(&ps.gravity)?,
            friction: k(&ps.friction)?,
            friction_coefficients: k(&ps.friction_coefficients)?,
            terms: k(&ps.terms)?,
            kinetic_energy: k(&ps.kinetic_energy)?,
            potential_energy: k(&ps.potential_energy)?,
            joint_positions: k(&ps.joint_positions)?,
            inverse_dynamics: k(&ps.inverse_dynamics)?,
            forward_dynamics: k(&ps.forward_dynamics)?,
            link_poses: k(&kin.link_poses)?,
            end_effector_pose: k(&kin.end_effector_pose)?,
            jacobian: k(&kin.jacobian)?,
            jacobian_dot_qd: k(&kin.jacobian_dot_qd)?,
        };
        let mut arm = RuntimeModel {
            name: model.name.clone(),
            joint_names: model.joints.iter().map(|j| j.name.clone()).collect(),
            param_names: names,
            param_values: values,
            kernels,
            dof: ps.mass_matrix.dof(),
            coefficients: (SVector::zeros(), SVector::zeros()),
        };
        arm.refresh();
        Ok(arm)
    }

    /// The parameters (name, value), in the model file's order.
    pub fn parameters(&self) -> impl Iterator<Item = (&str, f64)> + '_ {
        self.param_names
            .iter()
            .map(String::as_str)
            .zip(self.param_values.iter().copied())
    }

    /// The current value of a parameter.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        let i = self.param_names.iter().position(|n| n == name)?;
        Some(self.param_values[i])
    }

    /// Changes a parameter (no re-derivation: only the tapes' parameter prefix is rerun).
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), RuntimeModelError> {
        if !value.is_finite() {
            return Err(RuntimeModelError::Parameter(format!(
                "parameter `{name}`: {value} is not a finite number"
            )));
        }
        let Some(i) = self.param_names.iter().position(|n| n == name) else {
            return Err(RuntimeModelError::Parameter(format!(
                "unknown parameter `{name}`; the model has: {}",
                self.param_names.join(", ")
            )));
        };
        self.param_values[i] = value;
        self.refresh();
        Ok(())
    }

    fn refresh(&mut self) {
        let values = self.param_values.clone();
        for k in self.kernels.all_mut() {
            k.set_params(&values);
        }
        let n = self.dof;
        let zero = [0.0; N];
        self.coefficients =
            self.kernels
                .friction_coefficients
                .eval(&zero[..n], &zero[..n], &[], |o| {
                    (
                        SVector::from_fn(|i, _| if i < n { o[i] } else { 0.0 }),
                        SVector::from_fn(|i, _| if i < n { o[n + i] } else { 0.0 }),
                    )
                });
    }

    /// The joints in use of a state vector.
    #[inline]
    fn used<'v>(&self, v: &'v SVector<f64, N>) -> &'v [f64] {
        &v.as_slice()[..self.dof]
    }

    /// An `n x n` row-major output in an `N x N` matrix, `pad` on the padded diagonal.
    #[inline]
    fn matrix(&self, o: &[f64], pad: f64) -> SMatrix<f64, N, N> {
        let n = self.dof;
        SMatrix::from_fn(|i, j| match (i < n && j < n, i == j) {
            (true, _) => o[i * n + j],
            (false, true) => pad,
            (false, false) => 0.0,
        })
    }

    /// An `n`-vector output in an `N`-vector, `pad` (e.g. the input) beyond.
    #[inline]
    fn vector(&self, o: &[f64], pad: &SVector<f64, N>) -> SVector<f64, N> {
        let n = self.dof;
        SVector::from_fn(|i, _| if i < n { o[i] } else { pad[i] })
    }
}

impl<const N: usize> Dynamics<N> for RuntimeModel<N> {
    fn model_name(&self) -> &str {
        &self.name
    }

    fn dof(&self) -> usize {
        self.dof
    }

    fn joint_names(&self) -> [&str; N] {
        std::array::from_fn(|i| self.joint_names.get(i).map_or("pad", String::as_str))
    }

    fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let z = [0.0; N];
        let n = self.dof;
        self.kernels
            .mass_matrix
            .eval(self.used(q), &z[..n], &[], |o| self.matrix(o, 1.0))
    }

    fn other_effects(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let z = SVector::zeros();
        self.kernels
            .other_effects
            .eval(self.used(q), self.used(qd), &[], |o| self.vector(o, &z))
    }

    fn coriolis_matrix(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.kernels
            .coriolis_matrix
            .eval(self.used(q), self.used(qd), &[], |o| self.matrix(o, 0.0))
    }

    fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let z = SVector::zeros();
        self.kernels
            .gravity
            .eval(self.used(q), self.used(&z), &[], |o| self.vector(o, &z))
    }

    fn friction_coefficients(&self) -> (SVector<f64, N>, SVector<f64, N>) {
        self.coefficients
    }

    fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let z = SVector::zeros();
        self.kernels
            .friction
            .eval(self.used(&z), self.used(qd), &[], |o| self.vector(o, &z))
    }

    fn kinetic_energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        let pads: f64 = qd.iter().skip(self.dof).map(|v| 0.5 * v * v).sum();
        self.kernels
            .kinetic_energy
            .eval(self.used(q), self.used(qd), &[], |o| o[0])
            + pads
    }

    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        let z = SVector::zeros();
        self.kernels
            .potential_energy
            .eval(self.used(q), self.used(&z), &[], |o| o[0])
    }

    fn joint_positions(&self, q: &SVector<f64, N>) -> [Vector3<f64>; N] {
        let z = SVector::zeros();
        let n = self.dof;
        self.kernels
            .joint_positions
            .eval(self.used(q), self.used(&z), &[], |o| {
                // Padded joints sit at the end effector: nothing more is drawn.
                std::array::from_fn(|i| {
                    let k = 3 * i.min(n - 1);
                    Vector3::new(o[k], o[k + 1], o[k + 2])
                })
            })
    }

    fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.kernels
            .inverse_dynamics
            .eval(self.used(q), self.used(qd), self.used(qdd), |o| {
                self.vector(o, qdd)
            })
    }

    fn forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, DynamicsError> {
        let n = self.dof;
        let (qdd, pivots, diag) =
            self.kernels
                .forward_dynamics
                .eval(self.used(q), self.used(qd), self.used(tau), |o| {
                    (
                        self.vector(o, tau),
                        std::array::from_fn(|i| if i < n { o[n + i] } else { 1.0 }),
                        std::array::from_fn(|i| if i < n { o[2 * n + i] } else { 1.0 }),
                    )
                });
        robot_runtime::forward::checked_accelerations(self, (q, qd, tau), qdd, pivots, diag)
    }

    fn terms(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> Terms<N> {
        let z = SVector::zeros();
        let n = self.dof;
        self.kernels
            .terms
            .eval(self.used(q), self.used(qd), &[], |o| {
                let nn = n * n;
                Terms {
                    mass_matrix: self.matrix(o, 1.0),
                    other_effects: self.vector(&o[nn..], &z),
                    gravity: self.vector(&o[nn + n..], &z),
                    friction: self.vector(&o[nn + 2 * n..], &z),
                }
            })
    }
}

impl<const N: usize> Kinematics<N> for RuntimeModel<N> {
    fn link_poses(&self, q: &SVector<f64, N>) -> [(Matrix3<f64>, Vector3<f64>); N] {
        let z = SVector::zeros();
        let n = self.dof;
        self.kernels
            .link_poses
            .eval(self.used(q), self.used(&z), &[], |o| {
                // Padded joints share the end effector's frame.
                std::array::from_fn(|i| {
                    let p = &o[12 * i.min(n - 1)..];
                    (
                        Matrix3::from_row_slice(&p[..9]),
                        Vector3::new(p[9], p[10], p[11]),
                    )
                })
            })
    }

    fn end_effector_pose(&self, q: &SVector<f64, N>) -> (Matrix3<f64>, Vector3<f64>) {
        let z = SVector::zeros();
        self.kernels
            .end_effector_pose
            .eval(self.used(q), self.used(&z), &[], |o| {
                (
                    Matrix3::from_row_slice(&o[..9]),
                    Vector3::new(o[9], o[10], o[11]),
                )
            })
    }

    fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 6, N> {
        let z = SVector::zeros();
        let n = self.dof;
        self.kernels
            .jacobian
            .eval(self.used(q), self.used(&z), &[], |o| {
                SMatrix::from_fn(|r, c| if c < n { o[r * n + c] } else { 0.0 })
            })
    }

    fn jacobian_dot_qd(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, 6> {
        self.kernels
            .jacobian_dot_qd
            .eval(self.used(q), self.used(qd), &[], |o| {
                SVector::from_fn(|i, _| o[i])
            })
    }
}
