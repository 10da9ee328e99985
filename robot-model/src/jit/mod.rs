//! The compiled back end for [`Program`]s: each program's state stage becomes machine code
//! at load time, through Cranelift (`jit` feature).
//!
//! One SSA node is one Cranelift instruction, in the program's order, so the machine code
//! computes what the [`Tape`](robot_symbolic::codegen::Tape) interpreter computes, operation
//! for operation: `+ - * /`, negation and `sqrt` are IEEE operations in both, and `sin`,
//! `cos`, `sin_cos`, `tan` and `powf` call the same Rust functions the tape calls. Results are
//! therefore equal bit for bit (the tests hold the two together). The parameter stage
//! (everything that depends on the parameters only) is not compiled: it is evaluated once per
//! parameter change, by the tape, into the `pre` values the compiled code reads.
//!
//! A long program is cut into functions of at most [`JitOptions::max_nodes`] nodes, called
//! in turn by a driver whose stack frame holds the values one piece leaves to a later one:
//! the register allocator's work grows faster than linearly with a function's size (the
//! 20-joint Coriolis matrix is 16,000 nodes). Each piece computes its sines and cosines
//! first, as a call clobbers every float register. The choices (pieces of 500 nodes,
//! Cranelift's `opt_level = none`, the backtracking allocator, modules compiled on two
//! threads) are measured in BENCHMARKS.md.

use std::mem::MaybeUninit;
use std::sync::Arc;

use cranelift_codegen::ir::{
    AbiParam, FuncRef, InstBuilder, StackSlotData, StackSlotKind, UserFuncName, Value, types,
};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{Linkage, Module, default_libcall_names};
use robot_symbolic::codegen::{Op, Program};

mod emit;

use emit::{Imports, Plan, emit};

/// Why programs could not be compiled (the host is not supported, or Cranelift refused).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("JIT compilation failed: {0}")]
pub struct JitError(String);

fn err(e: impl std::fmt::Display) -> JitError {
    JitError(e.to_string())
}

/// How programs are compiled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JitOptions {
    /// Cranelift's optimizer: `false` is `opt_level = none`, `true` is `speed`. The
    /// programs come folded and with their common subexpressions shared, so the optimizer
    /// finds next to nothing: it costs compile time and gains no speed (BENCHMARKS.md).
    pub optimize: bool,
    /// Most nodes of one compiled function (a longer program becomes several).
    pub max_nodes: usize,
    /// Threads compiling at once (each a module of its own).
    pub threads: usize,
}

impl Default for JitOptions {
    fn default() -> Self {
        JitOptions {
            optimize: false,
            max_nodes: 500,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get().min(4)),
        }
    }
}

/// The signature of every compiled function: `pre` (the parameter stage's values, by node
/// index), `q`, `qd`, `u`, `out`, `spill` (a piece's; the entry point ignores it).
type Piece =
    unsafe extern "C" fn(*const f64, *const f64, *const f64, *const f64, *mut f64, *mut f64);

/// The machine code of one [`compile`] call, freed with the last [`JitProgram`] using it.
struct Code(Option<JITModule>);

// SAFETY: the module is only touched while it is built (in `compile`, on one thread) and
// when it is dropped (by the last owner). Between the two, the code it holds is immutable
// and only called through plain function pointers, which any thread may do.
unsafe impl Send for Code {}
unsafe impl Sync for Code {}

impl Drop for Code {
    fn drop(&mut self) {
        if let Some(module) = self.0.take() {
            // SAFETY: this is the last owner: no `JitProgram` (and so no function pointer
            // into this memory) is left, and none is running.
            unsafe { module.free_memory() };
        }
    }
}

/// One program compiled to machine code: evaluate it with [`JitProgram::eval`].
#[derive(Clone)]
pub struct JitProgram {
    /// The program's function: its only piece, or a driver calling the pieces in turn with
    /// a spill buffer on its own stack.
    entry: Piece,
    pieces: usize,
    dof: usize,
    uses_u: bool,
    prefix: usize,
    outputs: usize,
    spill_len: usize,
    _code: Arc<Code>,
}

impl std::fmt::Debug for JitProgram {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JitProgram")
            .field("pieces", &self.pieces)
            .field("dof", &self.dof)
            .field("outputs", &self.outputs)
            .field("spill_len", &self.spill_len)
            .finish_non_exhaustive()
    }
}

impl JitProgram {
    /// Values that cross from one piece to a later one (0 for a single piece): they go
    /// through a buffer on the compiled code's stack.
    pub fn spill_len(&self) -> usize {
        self.spill_len
    }

    /// Number of values `pre` must hold: the program's parameter prefix.
    pub fn pre_len(&self) -> usize {
        self.prefix
    }

    /// Number of outputs.
    pub fn output_len(&self) -> usize {
        self.outputs
    }

    /// Number of compiled functions the program was cut into.
    pub fn pieces(&self) -> usize {
        self.pieces
    }

    /// Evaluates the state stage into `out`: `pre` holds the values of the program's
    /// parameter-only prefix (as [`Tape::eval_params`](robot_symbolic::codegen::Tape::eval_params)
    /// leaves them in its scratch), `q`, `qd` (and `u` when the program reads it) the state.
    /// Every output is written; the returned slice is `out`'s first
    /// [`JitProgram::output_len`] values.
    ///
    /// # Panics
    /// If a slice is shorter than the program needs.
    #[inline]
    pub fn eval<'o>(
        &self,
        pre: &[f64],
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        out: &'o mut [MaybeUninit<f64>],
    ) -> &'o [f64] {
        assert!(
            pre.len() >= self.prefix,
            "jit: {} prefix values expected",
            self.prefix
        );
        assert!(
            q.len() >= self.dof && qd.len() >= self.dof && (!self.uses_u || u.len() >= self.dof),
            "jit: {} joints expected",
            self.dof
        );
        assert!(
            out.len() >= self.outputs,
            "jit: {} outputs expected",
            self.outputs
        );
        let u = if self.uses_u {
            u.as_ptr()
        } else {
            std::ptr::null()
        };
        // SAFETY: the code reads `pre[..prefix]`, `q[..dof]`, `qd[..dof]`, `u[..dof]` (only
        // when `uses_u`) and writes `out[..outputs]`, whose lengths were checked above; the
        // module it lives in is kept alive by `_code`.
        unsafe {
            (self.entry)(
                pre.as_ptr(),
                q.as_ptr(),
                qd.as_ptr(),
                u,
                out.as_mut_ptr().cast(),
                std::ptr::null_mut(),
            );
            // SAFETY: the compiled code stores every output.
            std::slice::from_raw_parts(out.as_ptr().cast(), self.outputs)
        }
    }
}

// The functions the compiled code calls: the very ones the tape interpreter calls, so that
// both give the same bits.
extern "C" fn call_sin(x: f64) -> f64 {
    robot_runtime::trig::sin_cos(x).0
}
extern "C" fn call_cos(x: f64) -> f64 {
    robot_runtime::trig::sin_cos(x).1
}
extern "C" fn call_tan(x: f64) -> f64 {
    x.tan()
}
extern "C" fn call_powf(x: f64, y: f64) -> f64 {
    x.powf(y)
}
/// `sin_cos` into `out[0]`, `out[1]`.
///
/// # Safety
/// `out` points at two writable f64.
unsafe extern "C" fn call_sin_cos(x: f64, out: *mut f64) {
    let (s, c) = robot_runtime::trig::sin_cos(x);
    // SAFETY: the compiled code passes a 16-byte stack slot of its own.
    unsafe {
        *out = s;
        *out.add(1) = c;
    }
}

/// The sines and cosines of `n` angles at `x` into `out[0..n]` and `out[n..2n]`, four at a
/// time by `sin_cos_array` (each lane equal to `sin_cos` bit for bit, so the grouping
/// changes no result).
///
/// # Safety
/// `x` points at `n` readable f64 and `out` at `2n` writable ones, not overlapping.
unsafe extern "C" fn call_sin_cos_n(x: *const f64, out: *mut f64, n: usize) {
    // SAFETY: the compiled code passes a stack slot of its own of 3n values, the angles
    // first.
    let (x, out) = unsafe {
        (
            std::slice::from_raw_parts(x, n),
            std::slice::from_raw_parts_mut(out, 2 * n),
        )
    };
    let (sin, cos) = out.split_at_mut(n);
    let mut j = 0;
    while j + 4 <= n {
        let a = [x[j], x[j + 1], x[j + 2], x[j + 3]];
        let (s, c) = robot_runtime::trig::sin_cos_array(a);
        sin[j..j + 4].copy_from_slice(&s);
        cos[j..j + 4].copy_from_slice(&c);
        j += 4;
    }
    if j + 2 <= n {
        let (s, c) = robot_runtime::trig::sin_cos_array([x[j], x[j + 1]]);
        sin[j..j + 2].copy_from_slice(&s);
        cos[j..j + 2].copy_from_slice(&c);
        j += 2;
    }
    if j < n {
        (sin[j], cos[j]) = robot_runtime::trig::sin_cos(x[j]);
    }
}

/// Compiles the state stage of each program into machine code, all in one module.
///
/// With [`JitOptions::threads`] above 1, the programs are shared out (by size) among that
/// many threads, each compiling a module of its own.
pub fn compile(programs: &[&Program], opts: JitOptions) -> Result<Vec<JitProgram>, JitError> {
    let threads = opts.threads.clamp(1, programs.len().max(1));
    if threads == 1 {
        return compile_module(programs, opts);
    }
    // Largest first, each to the least loaded thread.
    let mut by_size: Vec<usize> = (0..programs.len()).collect();
    by_size.sort_by_key(|&i| std::cmp::Reverse(programs[i].nodes().len()));
    let mut groups: Vec<(usize, Vec<usize>)> = vec![(0, Vec::new()); threads];
    for i in by_size {
        let g = groups.iter_mut().min_by_key(|g| g.0).expect("threads > 1");
        g.0 += programs[i].nodes().len();
        g.1.push(i);
    }
    let compiled: Vec<Result<Vec<JitProgram>, JitError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = groups
            .iter()
            .map(|(_, members)| {
                let group: Vec<&Program> = members.iter().map(|&i| programs[i]).collect();
                scope.spawn(move || compile_module(&group, opts))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(JitError("a compiling thread panicked".into())))
            })
            .collect()
    });
    let mut slots: Vec<Option<JitProgram>> = vec![None; programs.len()];
    for ((_, members), result) in groups.iter().zip(compiled) {
        for (&i, jit) in members.iter().zip(result?) {
            slots[i] = Some(jit);
        }
    }
    Ok(slots
        .into_iter()
        .map(|s| s.expect("every program compiled"))
        .collect())
}

/// Compiles `programs` into one module, on this thread.
fn compile_module(programs: &[&Program], opts: JitOptions) -> Result<Vec<JitProgram>, JitError> {
    let mut flags = settings::builder();
    flags.set("use_colocated_libcalls", "false").map_err(err)?;
    flags.set("is_pic", "false").map_err(err)?;
    flags
        .set("opt_level", if opts.optimize { "speed" } else { "none" })
        .map_err(err)?;
    // The programs are built by our own lowering: the IR verifier would only cost time.
    flags.set("enable_verifier", "false").map_err(err)?;
    // The backtracking register allocator (the default): `single_pass` compiles 3x faster
    // but its code runs 2x slower (BENCHMARKS.md).
    let isa = cranelift_native::builder()
        .map_err(err)?
        .finish(settings::Flags::new(flags))
        .map_err(err)?;
    let mut jb = JITBuilder::with_isa(isa, default_libcall_names());
    jb.symbol("robot_sim_sin", call_sin as *const u8)
        .symbol("robot_sim_cos", call_cos as *const u8)
        .symbol("robot_sim_tan", call_tan as *const u8)
        .symbol("robot_sim_powf", call_powf as *const u8)
        .symbol("robot_sim_sin_cos", call_sin_cos as *const u8)
        .symbol("robot_sim_sin_cos_n", call_sin_cos_n as *const u8);
    let mut module = JITModule::new(jb);
    let imports = Imports::declare(&mut module)?;
    let ptr = module.target_config().pointer_type();
    let mut sig = module.make_signature();
    for _ in 0..6 {
        sig.params.push(AbiParam::new(ptr));
    }
    let tc = module.target_config();
    let mut ctx = module.make_context();
    let mut fctx = FunctionBuilderContext::new();
    let mut entries = Vec::with_capacity(programs.len());
    let mut next_id = 0u32;
    let mut declare = |module: &mut JITModule| {
        next_id += 1;
        module
            .declare_function(&format!("f{next_id}"), Linkage::Local, &sig)
            .map_err(err)
    };
    for p in programs {
        let plan = Plan::new(p, opts.max_nodes.max(1));
        let mut ids = Vec::with_capacity(plan.pieces.len());
        for piece in 0..plan.pieces.len() {
            let id = declare(&mut module)?;
            ctx.func.signature = sig.clone();
            ctx.func.name = UserFuncName::user(0, id.as_u32());
            {
                let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
                let refs = imports.refs(&mut module, b.func);
                emit(&mut b, p, &plan, piece, &refs);
                b.finalize(tc);
            }
            module.define_function(id, &mut ctx).map_err(err)?;
            module.clear_context(&mut ctx);
            ids.push(id);
        }
        let entry = if let [only] = ids[..] {
            only
        } else {
            let id = declare(&mut module)?;
            ctx.func.signature = sig.clone();
            ctx.func.name = UserFuncName::user(0, id.as_u32());
            {
                let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
                let pieces: Vec<FuncRef> = ids
                    .iter()
                    .map(|&f| module.declare_func_in_func(f, b.func))
                    .collect();
                drive(&mut b, &pieces, plan.spill_len, ptr);
                b.finalize(tc);
            }
            module.define_function(id, &mut ctx).map_err(err)?;
            module.clear_context(&mut ctx);
            id
        };
        entries.push((entry, ids.len(), plan.spill_len));
    }
    module.finalize_definitions().map_err(err)?;
    let functions: Vec<Piece> = entries
        .iter()
        .map(|&(id, _, _)| {
            let f = module.get_finalized_function(id);
            // SAFETY: every function was defined with the `Piece` signature.
            unsafe { std::mem::transmute::<*const u8, Piece>(f) }
        })
        .collect();
    let code = Arc::new(Code(Some(module)));
    Ok(programs
        .iter()
        .zip(entries)
        .zip(functions)
        .map(|((p, (_, pieces, spill_len)), entry)| JitProgram {
            entry,
            pieces,
            dof: p.dof(),
            uses_u: p.nodes().iter().any(|n| matches!(n.op, Op::U(_))),
            prefix: p.param_prefix(),
            outputs: p.outputs().len(),
            spill_len,
            _code: code.clone(),
        })
        .collect())
}

/// The driver of a program cut into pieces: a spill buffer in its stack frame, then each
/// piece called in turn with the same inputs.
fn drive(b: &mut FunctionBuilder, pieces: &[FuncRef], spill_len: usize, ptr: types::Type) {
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    let mut args: Vec<Value> = b.block_params(block).to_vec();
    let bytes = u32::try_from(8 * spill_len.max(1)).expect("a spill buffer under 4 GiB");
    let slot = b.create_sized_stack_slot(StackSlotData::new(StackSlotKind::ExplicitSlot, bytes, 3));
    args[5] = b.ins().stack_addr(ptr, slot, 0);
    for &f in pieces {
        b.ins().call(f, &args);
    }
    b.ins().return_(&[]);
}
