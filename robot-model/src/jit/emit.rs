//! The code of one program: how it is cut into pieces ([`Plan`]) and each piece's
//! Cranelift instructions, one per node ([`emit`]).

use std::collections::HashMap;

use cranelift_codegen::ir::{
    AbiParam, FuncRef, InstBuilder, MemFlagsData as MemFlags, StackSlotData, StackSlotKind, Value,
    condcodes::FloatCC, types,
};
use cranelift_frontend::FunctionBuilder;
use cranelift_jit::JITModule;
use cranelift_module::{FuncId, Linkage, Module};
use robot_symbolic::codegen::{Op, Program, TrigArg};

use super::{JitError, err};

/// The imported functions, declared once per module.
pub(super) struct Imports {
    sin: FuncId,
    cos: FuncId,
    tan: FuncId,
    powf: FuncId,
    sin_cos: FuncId,
    sin_cos_n: FuncId,
}

/// The imported functions as referenced from one function.
pub(super) struct Refs {
    sin: FuncRef,
    cos: FuncRef,
    tan: FuncRef,
    powf: FuncRef,
    sin_cos: FuncRef,
    sin_cos_n: FuncRef,
}

impl Imports {
    pub(super) fn declare(module: &mut JITModule) -> Result<Imports, JitError> {
        let f64p = AbiParam::new(types::F64);
        let ptr = AbiParam::new(module.target_config().pointer_type());
        let mut unary = module.make_signature();
        unary.params.push(f64p);
        unary.returns.push(f64p);
        let mut binary = unary.clone();
        binary.params.push(f64p);
        let mut sin_cos = module.make_signature();
        sin_cos.params.extend([f64p, ptr]);
        // (angles, out, count): out[j] = sin, out[count + j] = cos of angle j.
        let mut sin_cos_n = module.make_signature();
        sin_cos_n.params.extend([ptr, ptr, ptr]);
        let mut import = |name: &str, sig| {
            module
                .declare_function(name, Linkage::Import, sig)
                .map_err(err)
        };
        Ok(Imports {
            sin: import("robot_sim_sin", &unary)?,
            cos: import("robot_sim_cos", &unary)?,
            tan: import("robot_sim_tan", &unary)?,
            powf: import("robot_sim_powf", &binary)?,
            sin_cos: import("robot_sim_sin_cos", &sin_cos)?,
            sin_cos_n: import("robot_sim_sin_cos_n", &sin_cos_n)?,
        })
    }

    pub(super) fn refs(
        &self,
        module: &mut JITModule,
        func: &mut cranelift_codegen::ir::Function,
    ) -> Refs {
        Refs {
            sin: module.declare_func_in_func(self.sin, func),
            cos: module.declare_func_in_func(self.cos, func),
            tan: module.declare_func_in_func(self.tan, func),
            powf: module.declare_func_in_func(self.powf, func),
            sin_cos: module.declare_func_in_func(self.sin_cos, func),
            sin_cos_n: module.declare_func_in_func(self.sin_cos_n, func),
        }
    }
}

/// How a program is cut into pieces, and which values cross from one piece to a later one.
pub(super) struct Plan {
    /// The state stage's nodes in the order they are emitted: every sine and cosine (with
    /// what their arguments need) first, then the rest, each part in program order. A call
    /// clobbers every float register, so the calls come before values pile up.
    order: Vec<usize>,
    /// Ranges of `order`: the pieces.
    pub(super) pieces: Vec<std::ops::Range<usize>>,
    /// The piece computing each node (`None`: a prefix node, read from `pre`, or a leaf
    /// loaded where it is used).
    home: Vec<Option<usize>>,
    /// The spill slot of each node a later piece reads.
    slot: HashMap<usize, usize>,
    /// For a fused `sin`/`cos` pair: the partner of each node.
    partner: HashMap<usize, usize>,
    /// The sines and cosines computed together by one `sin_cos_n` call (their arguments
    /// need no other trigonometry): each argument with its sine and cosine nodes. Empty
    /// when fewer than two arguments qualify.
    group: Vec<TrigArg>,
    pub(super) spill_len: usize,
}

impl Plan {
    pub(super) fn new(p: &Program, max_nodes: usize) -> Plan {
        let nodes = p.nodes();
        let prefix = p.param_prefix();
        // The cosine partner of each sine of the same argument (hash-consing makes each
        // pair unique), as the tape fuses them.
        let mut sin_of = HashMap::new();
        let mut cos_of = HashMap::new();
        for (i, n) in nodes.iter().enumerate().skip(prefix) {
            match n.op {
                Op::Sin(a) => {
                    sin_of.insert(a.index(), i);
                }
                Op::Cos(a) => {
                    cos_of.insert(a.index(), i);
                }
                _ => {}
            }
        }
        let mut partner = HashMap::new();
        for (a, &s) in &sin_of {
            if let Some(&c) = cos_of.get(a) {
                partner.insert(s, c);
                partner.insert(c, s);
            }
        }
        let mut early = vec![false; nodes.len()];
        for i in (prefix..nodes.len()).rev() {
            if matches!(nodes[i].op, Op::Sin(_) | Op::Cos(_)) {
                early[i] = true;
            }
            if early[i] {
                for a in nodes[i].op.args() {
                    early[a.index()] = true;
                }
            }
        }
        let group = p.trig_group(prefix);
        let in_group: std::collections::HashSet<usize> = group
            .iter()
            .flat_map(|t| [t.sin, t.cos].into_iter().flatten())
            .collect();
        // What the group's arguments need (no trigonometry, by the group's choice).
        let need = p.needed_by(&group);
        // The group's arguments, the group, the other trigonometry, the rest.
        let mut order: Vec<usize> = (prefix..nodes.len()).filter(|&i| need[i]).collect();
        let group_at = order.len()..order.len() + in_group.len();
        order.extend((prefix..nodes.len()).filter(|i| in_group.contains(i)));
        order.extend(
            (prefix..nodes.len()).filter(|&i| early[i] && !need[i] && !in_group.contains(&i)),
        );
        order.extend((prefix..nodes.len()).filter(|&i| !early[i]));
        let mut pieces = Vec::new();
        let mut start = 0;
        while start < order.len() {
            let mut end = (start + max_nodes).min(order.len());
            if group_at.contains(&end) && end > group_at.start {
                // The group is one call: one piece holds it whole.
                end = group_at.end;
            }
            pieces.push(start..end);
            start = end;
        }
        if pieces.is_empty() {
            // Outputs only (parameters or literals): one piece stores them.
            pieces.push(0..0);
        }
        let mut home = vec![None; nodes.len()];
        for (k, r) in pieces.iter().enumerate() {
            for &i in &order[r.clone()] {
                if !nodes[i].op.is_leaf() {
                    home[i] = Some(k);
                }
            }
        }
        // A fused pair is computed where its first node is.
        for (&a, &b) in &partner {
            if a < b {
                home[b] = home[a];
            }
        }
        let mut slot = HashMap::new();
        let need = |i: usize, piece: usize, slot: &mut HashMap<usize, usize>| {
            if home[i].is_some_and(|h| h < piece) {
                let next = slot.len();
                slot.entry(i).or_insert(next);
            }
        };
        for (k, r) in pieces.iter().enumerate() {
            for &i in &order[r.clone()] {
                for a in nodes[i].op.args() {
                    need(a.index(), k, &mut slot);
                }
            }
        }
        let last = pieces.len() - 1;
        for o in p.outputs() {
            // Outputs are stored by the last piece: any node of an earlier one crosses.
            need(o.node.index(), last, &mut slot);
        }
        let spill_len = slot.len();
        Plan {
            order,
            pieces,
            home,
            slot,
            partner,
            group,
            spill_len,
        }
    }
}

/// Emits piece `k` of program `p`.
pub(super) fn emit(b: &mut FunctionBuilder, p: &Program, plan: &Plan, k: usize, refs: &Refs) {
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    let args: [Value; 6] = std::array::from_fn(|i| b.block_params(block)[i]);
    let [pre, q, qd, u, out, spill] = args;
    let slot = b.create_sized_stack_slot(StackSlotData::new(StackSlotKind::ExplicitSlot, 16, 3));
    let mut e = Emitter {
        p,
        plan,
        piece: k,
        vals: HashMap::new(),
        inputs: [pre, q, qd, u, spill],
    };
    let nodes = p.nodes();
    for &i in &plan.order[plan.pieces[k].clone()] {
        if plan.home[i] != Some(k) || e.vals.contains_key(&i) {
            continue; // a leaf (loaded where used), or the second of a fused pair
        }
        if plan
            .group
            .iter()
            .any(|t| t.sin == Some(i) || t.cos == Some(i))
        {
            group_call(b, &mut e, refs);
            continue;
        }
        let v = match nodes[i].op {
            Op::Add(x, y) => {
                let (x, y) = (e.get(b, x.index()), e.get(b, y.index()));
                b.ins().fadd(x, y)
            }
            Op::Sub(x, y) => {
                let (x, y) = (e.get(b, x.index()), e.get(b, y.index()));
                b.ins().fsub(x, y)
            }
            Op::Mul(x, y) => {
                let (x, y) = (e.get(b, x.index()), e.get(b, y.index()));
                b.ins().fmul(x, y)
            }
            Op::Div(x, y) => {
                let (x, y) = (e.get(b, x.index()), e.get(b, y.index()));
                b.ins().fdiv(x, y)
            }
            Op::Powf(x, y) => {
                let (x, y) = (e.get(b, x.index()), e.get(b, y.index()));
                let call = b.ins().call(refs.powf, &[x, y]);
                b.inst_results(call)[0]
            }
            Op::Neg(x) => {
                let x = e.get(b, x.index());
                b.ins().fneg(x)
            }
            Op::Sqrt(x) => {
                let x = e.get(b, x.index());
                b.ins().sqrt(x)
            }
            Op::Tan(x) => {
                let x = e.get(b, x.index());
                let call = b.ins().call(refs.tan, &[x]);
                b.inst_results(call)[0]
            }
            Op::Sign(x) => {
                let x = e.get(b, x.index());
                sign(b, x)
            }
            Op::Sin(x) | Op::Cos(x) => {
                let is_sin = matches!(nodes[i].op, Op::Sin(_));
                let x = e.get(b, x.index());
                match plan.partner.get(&i) {
                    Some(&other) => {
                        let addr = b.ins().stack_addr(types::I64, slot, 0);
                        b.ins().call(refs.sin_cos, &[x, addr]);
                        let s = b.ins().stack_load(types::I64, types::F64, slot, 0);
                        let c = b.ins().stack_load(types::I64, types::F64, slot, 8);
                        let (mine, theirs) = if is_sin { (s, c) } else { (c, s) };
                        e.define(b, other, theirs);
                        mine
                    }
                    None => {
                        let f = if is_sin { refs.sin } else { refs.cos };
                        let call = b.ins().call(f, &[x]);
                        b.inst_results(call)[0]
                    }
                }
            }
            Op::Param(_) | Op::Q(_) | Op::Qd(_) | Op::U(_) | Op::Const(_) => unreachable!(),
        };
        e.define(b, i, v);
    }
    if k == plan.pieces.len() - 1 {
        for (j, o) in p.outputs().iter().enumerate() {
            let v = e.get(b, o.node.index());
            b.ins().store(MemFlags::trusted(), v, out, offset(j));
        }
    }
    b.ins().return_(&[]);
}

/// The plan's group of sines and cosines: the arguments stored side by side, one
/// `sin_cos_n` call, each result loaded and defined.
fn group_call(b: &mut FunctionBuilder, e: &mut Emitter, refs: &Refs) {
    let group = &e.plan.group;
    let n = group.len();
    let bytes = u32::try_from(24 * n).expect("fewer than 2^27 angles");
    let slot = b.create_sized_stack_slot(StackSlotData::new(StackSlotKind::ExplicitSlot, bytes, 3));
    for (j, t) in group.iter().enumerate() {
        let x = e.get(b, t.arg.index());
        b.ins().stack_store(types::I64, x, slot, offset(j));
    }
    let args = b.ins().stack_addr(types::I64, slot, 0);
    let out = b.ins().stack_addr(types::I64, slot, offset(n));
    let count = b.ins().iconst(types::I64, n as i64);
    b.ins().call(refs.sin_cos_n, &[args, out, count]);
    for (j, t) in group.iter().enumerate() {
        for (node, at) in [(t.sin, n + j), (t.cos, 2 * n + j)] {
            if let Some(node) = node {
                let v = b.ins().stack_load(types::I64, types::F64, slot, offset(at));
                e.define(b, node, v);
            }
        }
    }
}

/// Byte offset of f64 number `i`.
fn offset(i: usize) -> i32 {
    i32::try_from(8 * i).expect("fewer than 2^28 values")
}

/// MATLAB `sign` as `robot_symbolic::codegen::sign` computes it: 1, -1, 0 (also for -0),
/// and NaN for NaN.
fn sign(b: &mut FunctionBuilder, x: Value) -> Value {
    let zero = b.ins().f64const(0.0);
    let one = b.ins().f64const(1.0);
    let minus_one = b.ins().f64const(-1.0);
    let pos = b.ins().fcmp(FloatCC::GreaterThan, x, zero);
    let neg = b.ins().fcmp(FloatCC::LessThan, x, zero);
    let s = b.ins().select(neg, minus_one, zero);
    let s = b.ins().select(pos, one, s);
    let nan = b.ins().fcmp(FloatCC::Unordered, x, x);
    b.ins().select(nan, x, s)
}

/// The values of one piece, by node.
struct Emitter<'a> {
    p: &'a Program,
    plan: &'a Plan,
    piece: usize,
    vals: HashMap<usize, Value>,
    /// `pre`, `q`, `qd`, `u`, `spill`.
    inputs: [Value; 5],
}

impl Emitter<'_> {
    /// Records node `i`'s value, and spills it when a later piece reads it.
    fn define(&mut self, b: &mut FunctionBuilder, i: usize, v: Value) {
        self.vals.insert(i, v);
        if let Some(&s) = self.plan.slot.get(&i)
            && self.plan.home[i] == Some(self.piece)
        {
            b.ins()
                .store(MemFlags::trusted(), v, self.inputs[4], offset(s));
        }
    }

    /// Node `i`'s value in this piece: computed here, or loaded (once) from an input, `pre`
    /// or the spill buffer, or a literal.
    fn get(&mut self, b: &mut FunctionBuilder, i: usize) -> Value {
        if let Some(&v) = self.vals.get(&i) {
            return v;
        }
        let [pre, q, qd, u, spill] = self.inputs;
        let load = |b: &mut FunctionBuilder, base, at: usize| {
            b.ins().load(
                types::F64,
                MemFlags::trusted().with_readonly(),
                base,
                offset(at),
            )
        };
        let v = match self.p.nodes()[i].op {
            Op::Const(c) => b.ins().f64const(c),
            Op::Q(j) => load(b, q, j as usize),
            Op::Qd(j) => load(b, qd, j as usize),
            Op::U(j) => load(b, u, j as usize),
            _ if i < self.p.param_prefix() => load(b, pre, i),
            _ => {
                let s = self.plan.slot[&i];
                b.ins()
                    .load(types::F64, MemFlags::trusted(), spill, offset(s))
            }
        };
        self.vals.insert(i, v);
        v
    }
}
