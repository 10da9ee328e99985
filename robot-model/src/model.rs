//! [`RuntimeModel`]: the programs of a model file, built at run time, and its parameters.

use nalgebra::SVector;
use robot_symbolic::ParamMode;
use robot_symbolic::codegen::recursive::kinematics;
use robot_symbolic::codegen::{Program, Programs, Strategy, choose};
use robot_symbolic::derive::Arm;
use robot_symbolic::model::Model;

use crate::RuntimeModelError;
use crate::kernel::Kernel;

/// How a run-time model's programs are evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// Machine code compiled at load time (the `jit` feature); the tapes without the
    /// feature, or where the host has no Cranelift back end.
    #[default]
    Jit,
    /// The tape interpreter: the reference the machine code is tested against.
    Tape,
}

impl Backend {
    /// "machine code" or "tapes", as the command line prints it.
    pub fn label(self) -> &'static str {
        match self {
            Backend::Jit => "machine code",
            Backend::Tape => "tapes",
        }
    }
}

/// An `N`-joint arm derived from a model file at run time, implementing
/// [`Dynamics`](robot_runtime::Dynamics) and [`Kinematics`](robot_runtime::Kinematics)
/// through machine code compiled at load time or the tapes (see [`Backend`]).
///
/// Immutable but for [`RuntimeModel::set_parameter`], and `Send` and `Sync`: threads share
/// one model without locks or copies (see the crate's documentation).
/// [`RuntimeModel::padded`] fits an arm of fewer joints into a larger `N`.
#[derive(Debug, Clone)]
pub struct RuntimeModel<const N: usize> {
    pub(crate) name: String,
    pub(crate) joint_names: Vec<String>,
    param_names: Vec<String>,
    param_values: Vec<f64>,
    pub(crate) kernels: Kernels,
    backend: Backend,
    /// Why the machine code could not be made, when [`Backend::Jit`] was asked for.
    jit_error: Option<String>,
    /// Joints of the model (`N` unless padded, see [`RuntimeModel::padded`]).
    pub(crate) dof: usize,
    /// Viscous and Coulomb coefficients: parameters only, so computed once.
    pub(crate) coefficients: (SVector<f64, N>, SVector<f64, N>),
}

impl<const N: usize> RuntimeModel<N> {
    /// Builds the programs of `model` (symbolic parameters; per function the cheaper of the
    /// closed form and the recursion, the recursion alone for large arms) and compiles
    /// them ([`Backend::Jit`]); the parameters take the model's current values.
    pub fn new(model: &Model) -> Result<Self, RuntimeModelError> {
        Self::with_strategy(model, Strategy::Auto)
    }

    /// An arm of at most `N` joints in an `N`-joint interface: the joints beyond the
    /// model's are decoupled, of unit inertia, unactuated, and stay at rest
    /// ([`Dynamics::dof`](robot_runtime::Dynamics::dof) tells how many are real). One pipeline instantiated for, say,
    /// `N = 32` then runs every arm of 9 to 32 joints.
    pub fn padded(model: &Model) -> Result<Self, RuntimeModelError> {
        Self::check_padded(model)?;
        let choice = choose(model, &ParamMode::Symbolic, Strategy::Auto).map_err(|e| {
            RuntimeModelError::Derivation {
                model: model.name.clone(),
                message: e.to_string(),
            }
        })?;
        Self::compile(model, &choice.programs, Backend::default())
    }

    /// [`RuntimeModel::padded`] from programs built from `model` with
    /// [`ParamMode::Symbolic`] (e.g. by [`robot_symbolic::codegen::choose_within`]).
    pub fn padded_from_programs(model: &Model, ps: &Programs) -> Result<Self, RuntimeModelError> {
        Self::padded_from_programs_on(model, ps, Backend::default())
    }

    /// [`RuntimeModel::padded_from_programs`] evaluated by `backend`.
    pub fn padded_from_programs_on(
        model: &Model,
        ps: &Programs,
        backend: Backend,
    ) -> Result<Self, RuntimeModelError> {
        Self::check_padded(model)?;
        if ps.mass_matrix.dof() != model.joints.len() {
            return Err(RuntimeModelError::WrongDof {
                model: model.name.clone(),
                expected: model.joints.len(),
                got: ps.mass_matrix.dof(),
            });
        }
        Self::compile(model, ps, backend)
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
        Self::from_programs_on(model, ps, Backend::default())
    }

    /// [`RuntimeModel::from_programs`] evaluated by `backend`.
    pub fn from_programs_on(
        model: &Model,
        ps: &Programs,
        backend: Backend,
    ) -> Result<Self, RuntimeModelError> {
        if ps.mass_matrix.dof() != N {
            return Err(RuntimeModelError::WrongDof {
                model: model.name.clone(),
                expected: N,
                got: ps.mass_matrix.dof(),
            });
        }
        Self::compile(model, ps, backend)
    }

    fn compile(model: &Model, ps: &Programs, backend: Backend) -> Result<Self, RuntimeModelError> {
        let derivation = |e: robot_symbolic::LowerError| RuntimeModelError::Derivation {
            model: model.name.clone(),
            message: e.to_string(),
        };
        let arm = Arm::new(model, &ParamMode::Symbolic).map_err(derivation)?;
        let kin = kinematics::programs(&arm);
        let names: Vec<String> = model.parameters.iter().map(|p| p.name.clone()).collect();
        let values: Vec<f64> = model.parameters.iter().map(|p| p.value).collect();
        let programs: [&Program; 16] = [
            &ps.mass_matrix,
            &ps.other_effects,
            &ps.coriolis_matrix,
            &ps.gravity,
            &ps.friction,
            &ps.friction_coefficients,
            &ps.terms,
            &ps.kinetic_energy,
            &ps.potential_energy,
            &ps.joint_positions,
            &ps.inverse_dynamics,
            &ps.forward_dynamics,
            &kin.link_poses,
            &kin.end_effector_pose,
            &kin.jacobian,
            &kin.jacobian_dot_qd,
        ];
        let k = |i: usize| Kernel::new(programs[i], &names);
        let mut kernels = Kernels {
            mass_matrix: k(0)?,
            other_effects: k(1)?,
            coriolis_matrix: k(2)?,
            gravity: k(3)?,
            friction: k(4)?,
            friction_coefficients: k(5)?,
            terms: k(6)?,
            kinetic_energy: k(7)?,
            potential_energy: k(8)?,
            joint_positions: k(9)?,
            inverse_dynamics: k(10)?,
            forward_dynamics: k(11)?,
            link_poses: k(12)?,
            end_effector_pose: k(13)?,
            jacobian: k(14)?,
            jacobian_dot_qd: k(15)?,
        };
        let (backend, jit_error) = match backend {
            Backend::Tape => (Backend::Tape, None),
            Backend::Jit => match kernels.compile(&programs) {
                Ok(true) => (Backend::Jit, None),
                // Built without the `jit` feature: the tapes, as configured.
                Ok(false) => (Backend::Tape, None),
                Err(why) => (Backend::Tape, Some(why)),
            },
        };
        let mut arm = RuntimeModel {
            name: model.name.clone(),
            joint_names: model.joints.iter().map(|j| j.name.clone()).collect(),
            param_names: names,
            param_values: values,
            kernels,
            backend,
            jit_error,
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

    /// How the programs are evaluated: [`Backend::Tape`] when asked for, or when the
    /// machine code could not be made (see [`RuntimeModel::jit_error`]).
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// Why the machine code asked for could not be made (the tapes run instead).
    pub fn jit_error(&self) -> Option<&str> {
        self.jit_error.as_deref()
    }

    /// Changes a parameter (no re-derivation: only the programs' parameter stage is rerun).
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
                .eval::<N, _>(&zero[..n], &zero[..n], &[], |o| {
                    (
                        SVector::from_fn(|i, _| if i < n { o[i] } else { 0.0 }),
                        SVector::from_fn(|i, _| if i < n { o[n + i] } else { 0.0 }),
                    )
                });
    }
}

/// The programs of a model, one per function of `Dynamics` and `Kinematics`.
#[derive(Debug, Clone)]
pub(crate) struct Kernels {
    pub(crate) mass_matrix: Kernel,
    pub(crate) other_effects: Kernel,
    pub(crate) coriolis_matrix: Kernel,
    pub(crate) gravity: Kernel,
    pub(crate) friction: Kernel,
    pub(crate) friction_coefficients: Kernel,
    pub(crate) terms: Kernel,
    pub(crate) kinetic_energy: Kernel,
    pub(crate) potential_energy: Kernel,
    pub(crate) joint_positions: Kernel,
    pub(crate) inverse_dynamics: Kernel,
    pub(crate) forward_dynamics: Kernel,
    pub(crate) link_poses: Kernel,
    pub(crate) end_effector_pose: Kernel,
    pub(crate) jacobian: Kernel,
    pub(crate) jacobian_dot_qd: Kernel,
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

impl Kernels {
    /// Compiles every program to machine code, in one module (`programs` in
    /// [`Kernels::all_mut`]'s order).
    /// `Ok(false)`: built without the `jit` feature.
    #[cfg(feature = "jit")]
    fn compile(&mut self, programs: &[&Program; 16]) -> Result<bool, String> {
        let code = crate::jit::compile(programs, crate::jit::JitOptions::default())
            .map_err(|e| e.to_string())?;
        for (k, c) in self.all_mut().into_iter().zip(code) {
            k.set_jit(c);
        }
        Ok(true)
    }

    #[cfg(not(feature = "jit"))]
    fn compile(&mut self, _: &[&Program; 16]) -> Result<bool, String> {
        Ok(false)
    }
}
