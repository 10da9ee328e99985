//! One program of a run-time model, ready to evaluate: its tape, the values of its
//! parameter stage, and (with the `jit` feature) its machine code.

use std::cell::RefCell;
#[cfg(feature = "jit")]
use std::mem::MaybeUninit;

use robot_symbolic::codegen::{Program, Tape};

use crate::RuntimeModelError;
#[cfg(feature = "jit")]
use crate::jit::JitProgram;

/// One program: immutable once its parameters are set, so that threads share it freely.
#[derive(Debug, Clone)]
pub(crate) struct Kernel {
    tape: Tape,
    /// Input index of each tape parameter in the model's parameter list.
    param_index: Vec<usize>,
    /// The values of the parameter-only prefix of the program (its first nodes), computed
    /// once per parameter change: the state stage reads them.
    pre: Vec<f64>,
    #[cfg(feature = "jit")]
    jit: Option<JitProgram>,
}

/// Room for the outputs of any program of an `N`-joint arm (at most N*N + 12 N values:
/// `terms` has N*N + 3N, `link_poses` 12N), on the caller's stack.
#[cfg(feature = "jit")]
#[repr(C)]
struct Outputs<const N: usize> {
    square: [[f64; N]; N],
    rows: [[f64; N]; 12],
}

thread_local! {
    /// The tapes' scratch, one per thread: a tape evaluates in it (the parameter stage
    /// copied in first), so that a model shared by threads needs no lock. The compiled
    /// code needs none (its values live in registers and its own stack frame).
    static SCRATCH: RefCell<(Vec<f64>, Vec<f64>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

impl Kernel {
    pub(crate) fn new(program: &Program, names: &[String]) -> Result<Self, RuntimeModelError> {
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
        Ok(Kernel {
            pre: vec![0.0; program.param_prefix()],
            tape,
            param_index,
            #[cfg(feature = "jit")]
            jit: None,
        })
    }

    /// Attaches the program's machine code.
    #[cfg(feature = "jit")]
    pub(crate) fn set_jit(&mut self, jit: JitProgram) {
        self.jit = Some(jit);
    }

    /// Recomputes the parameter-only prefix (once per parameter change).
    pub(crate) fn set_params(&mut self, values: &[f64]) {
        let params: Vec<f64> = self.param_index.iter().map(|&i| values[i]).collect();
        let mut scratch = vec![0.0; self.tape.scratch_len()];
        self.tape.eval_params(&params, &mut scratch);
        let n = self.pre.len();
        self.pre.copy_from_slice(&scratch[..n]);
    }

    /// Evaluates the program at a state (`q`, `qd` and `u` of the joints in use) and hands
    /// its outputs to `read`; `N` bounds the outputs (see [`Outputs`]).
    #[inline]
    #[cfg_attr(not(feature = "jit"), allow(clippy::extra_unused_type_parameters))]
    pub(crate) fn eval<const N: usize, R>(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        read: impl FnOnce(&[f64]) -> R,
    ) -> R {
        #[cfg(feature = "jit")]
        if let Some(jit) = &self.jit {
            let mut buf = MaybeUninit::<Outputs<N>>::uninit();
            let len = std::mem::size_of::<Outputs<N>>() / std::mem::size_of::<f64>();
            // SAFETY: `Outputs<N>` is `repr(C)` arrays of f64 only, `len` f64 in a row;
            // `MaybeUninit<f64>` has f64's layout and needs no initialisation.
            let out = unsafe {
                std::slice::from_raw_parts_mut(buf.as_mut_ptr().cast::<MaybeUninit<f64>>(), len)
            };
            return read(jit.eval(&self.pre, q, qd, u, out));
        }
        SCRATCH.with(|cell| match cell.try_borrow_mut() {
            Ok(mut bufs) => {
                let (scratch, out) = &mut *bufs;
                self.eval_tape(q, qd, u, scratch, out);
                read(out)
            }
            // Only if `read` itself evaluates a tape (it does not): buffers of its own.
            Err(_) => {
                let (mut scratch, mut out) = (Vec::new(), Vec::new());
                self.eval_tape(q, qd, u, &mut scratch, &mut out);
                read(&out)
            }
        })
    }

    fn eval_tape(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        scratch: &mut Vec<f64>,
        out: &mut Vec<f64>,
    ) {
        if scratch.len() < self.tape.scratch_len() {
            scratch.resize(self.tape.scratch_len(), 0.0);
        }
        out.resize(self.tape.output_len(), 0.0);
        scratch[..self.pre.len()].copy_from_slice(&self.pre);
        self.tape.eval_state(q, qd, u, out, scratch);
    }
}
