//! The interpreted backend: a [`Program`] compiled into a flat list of instructions over a
//! scratch buffer, for models derived at run time (no allocation per call).

use super::ir::{Id, Op, Program};

/// One instruction; operands and destinations are scratch slots.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Instr {
    Add(u32, u32, u32),
    Sub(u32, u32, u32),
    Mul(u32, u32, u32),
    Div(u32, u32, u32),
    Powf(u32, u32, u32),
    Neg(u32, u32),
    Sqrt(u32, u32),
    Sin(u32, u32),
    Cos(u32, u32),
    Tan(u32, u32),
    Sign(u32, u32),
    /// `(sin, cos)` destinations, argument.
    SinCos(u32, u32, u32),
}

/// A compiled program: evaluate it with [`Tape::eval`].
///
/// Input layout (`inputs`, length [`Tape::input_len`]): the model parameters in
/// [`Tape::params`] order (the model file's order; none when folded), then `q[0..N]`, then
/// `qd[0..N]`, then, for the programs that read a third vector ([`Op::U`]: the
/// accelerations of inverse dynamics, the torques of forward dynamics), `u[0..N]`. Outputs (length [`Tape::output_len`]) are in the program's output order
/// (see [`super::Programs`]). `scratch` must hold at least [`Tape::scratch_len`] values.
///
/// The parameter-only part can be hoisted: [`Tape::eval_params`] once per parameter change,
/// then [`Tape::eval_state`] per state, which skips it.
#[derive(Clone, Debug, PartialEq)]
pub struct Tape {
    params: Vec<String>,
    dof: usize,
    /// (slot, input index) for parameter inputs.
    param_loads: Vec<(u32, u32)>,
    /// (slot, value) for literals.
    consts: Vec<(u32, f64)>,
    /// (slot, input index) for q, qd and u inputs.
    state_loads: Vec<(u32, u32)>,
    /// Whether the program reads the third input vector.
    uses_u: bool,
    /// Instructions; the first `n_param_instrs` depend on parameters only.
    instrs: Vec<Instr>,
    n_param_instrs: usize,
    outputs: Vec<u32>,
    scratch_len: usize,
}

impl Program {
    /// Compiles the program into a [`Tape`].
    pub fn tape(&self) -> Tape {
        Tape::new(self)
    }
}

impl Tape {
    /// Compiles a program (slot `i` holds node `i`).
    pub fn new(p: &Program) -> Tape {
        // Slot `i` holds node `i`.
        let slot = |id: Id| id.index() as u32;
        let np = p.params().len() as u32;
        let dof = p.dof() as u32;
        let mut t = Tape {
            params: p.params().to_vec(),
            dof: p.dof(),
            param_loads: Vec::new(),
            consts: Vec::new(),
            state_loads: Vec::new(),
            uses_u: p.nodes().iter().any(|n| matches!(n.op, Op::U(_))),
            instrs: Vec::new(),
            n_param_instrs: 0,
            outputs: p.outputs().iter().map(|o| slot(o.node)).collect(),
            scratch_len: p.nodes().len().max(1),
        };
        // The cosine partner of each sine, so that one sin_cos fills both.
        let (mut sin_of, mut cos_of) = (
            std::collections::HashMap::new(),
            std::collections::HashMap::new(),
        );
        for (i, n) in p.nodes().iter().enumerate() {
            match n.op {
                Op::Sin(a) => sin_of.insert(slot(a), i as u32),
                Op::Cos(a) => cos_of.insert(slot(a), i as u32),
                _ => None,
            };
        }
        let mut fused = vec![false; p.nodes().len()];
        let prefix = p.param_prefix();
        for (i, n) in p.nodes().iter().enumerate() {
            let d = i as u32;
            if i == prefix {
                t.n_param_instrs = t.instrs.len();
            }
            let ins = match n.op {
                Op::Param(k) => {
                    t.param_loads.push((d, k as u32));
                    continue;
                }
                Op::Q(k) => {
                    t.state_loads.push((d, np + k as u32));
                    continue;
                }
                Op::Qd(k) => {
                    t.state_loads.push((d, np + dof + k as u32));
                    continue;
                }
                Op::U(k) => {
                    t.state_loads.push((d, np + 2 * dof + k as u32));
                    continue;
                }
                Op::Const(c) => {
                    t.consts.push((d, c));
                    continue;
                }
                _ if fused[i] => continue,
                Op::Add(a, b) => Instr::Add(d, slot(a), slot(b)),
                Op::Sub(a, b) => Instr::Sub(d, slot(a), slot(b)),
                Op::Mul(a, b) => Instr::Mul(d, slot(a), slot(b)),
                Op::Div(a, b) => Instr::Div(d, slot(a), slot(b)),
                Op::Powf(a, b) => Instr::Powf(d, slot(a), slot(b)),
                Op::Neg(a) => Instr::Neg(d, slot(a)),
                Op::Sqrt(a) => Instr::Sqrt(d, slot(a)),
                Op::Sin(a) => match cos_of.get(&slot(a)) {
                    Some(&c) => {
                        fused[c as usize] = true;
                        Instr::SinCos(d, c, slot(a))
                    }
                    None => Instr::Sin(d, slot(a)),
                },
                Op::Cos(a) => match sin_of.get(&slot(a)) {
                    Some(&sn) => {
                        fused[sn as usize] = true;
                        Instr::SinCos(sn, d, slot(a))
                    }
                    None => Instr::Cos(d, slot(a)),
                },
                Op::Tan(a) => Instr::Tan(d, slot(a)),
                Op::Sign(a) => Instr::Sign(d, slot(a)),
            };
            t.instrs.push(ins);
        }
        if prefix >= p.nodes().len() {
            t.n_param_instrs = t.instrs.len();
        }
        t
    }

    /// Names of the parameter inputs, in input order.
    pub fn params(&self) -> &[String] {
        &self.params
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Length of `inputs`: parameters + 2N (+ N when the program reads `u`).
    pub fn input_len(&self) -> usize {
        self.params.len() + if self.uses_u { 3 } else { 2 } * self.dof
    }

    /// Whether the program reads the third input vector `u`.
    pub fn uses_u(&self) -> bool {
        self.uses_u
    }

    /// Length of `outputs`.
    pub fn output_len(&self) -> usize {
        self.outputs.len()
    }

    /// Minimum length of `scratch`.
    pub fn scratch_len(&self) -> usize {
        self.scratch_len
    }

    /// Number of instructions (a cost measure).
    pub fn len(&self) -> usize {
        self.instrs.len()
    }

    /// Whether there is no instruction (all outputs are inputs or literals).
    pub fn is_empty(&self) -> bool {
        self.instrs.is_empty()
    }

    /// Evaluates the whole program.
    ///
    /// # Panics
    /// If `inputs`, `outputs` or `scratch` is shorter than required.
    pub fn eval(&self, inputs: &[f64], outputs: &mut [f64], scratch: &mut [f64]) {
        let (np, n) = (self.params.len(), self.dof);
        self.eval_params(&inputs[..np], scratch);
        let u = if self.uses_u {
            &inputs[np + 2 * n..np + 3 * n]
        } else {
            &[]
        };
        self.eval_state(
            &inputs[np..np + n],
            &inputs[np + n..np + 2 * n],
            u,
            outputs,
            scratch,
        );
    }

    /// Computes the parameter-only prefix into `scratch` (literals, parameters and
    /// everything derived from them); [`Tape::eval_state`] then reuses it.
    pub fn eval_params(&self, params: &[f64], scratch: &mut [f64]) {
        assert!(
            params.len() >= self.params.len(),
            "tape: {} parameters expected",
            self.params.len()
        );
        assert!(
            scratch.len() >= self.scratch_len,
            "tape: scratch of {} expected",
            self.scratch_len
        );
        for &(d, c) in &self.consts {
            scratch[d as usize] = c;
        }
        for &(d, k) in &self.param_loads {
            scratch[d as usize] = params[k as usize];
        }
        run(&self.instrs[..self.n_param_instrs], scratch);
    }

    /// Evaluates the state-dependent part at `q`, `qd` and `u` (each of length N; `u` may
    /// be empty when [`Tape::uses_u`] is false), with `scratch` prepared by
    /// [`Tape::eval_params`] (and not modified since by another tape).
    pub fn eval_state(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        outputs: &mut [f64],
        scratch: &mut [f64],
    ) {
        assert!(
            q.len() >= self.dof && qd.len() >= self.dof,
            "tape: {} joints expected",
            self.dof
        );
        assert!(
            !self.uses_u || u.len() >= self.dof,
            "tape: a third input vector of {} expected",
            self.dof
        );
        assert!(
            outputs.len() >= self.outputs.len(),
            "tape: {} outputs expected",
            self.outputs.len()
        );
        let np = self.params.len();
        let n = self.dof;
        for &(d, k) in &self.state_loads {
            let k = k as usize - np;
            scratch[d as usize] = if k < n {
                q[k]
            } else if k < 2 * n {
                qd[k - n]
            } else {
                u[k - 2 * n]
            };
        }
        run(&self.instrs[self.n_param_instrs..], scratch);
        for (o, &s) in outputs.iter_mut().zip(&self.outputs) {
            *o = scratch[s as usize];
        }
    }
}

fn run(instrs: &[Instr], s: &mut [f64]) {
    for ins in instrs {
        match *ins {
            Instr::Add(d, a, b) => s[d as usize] = s[a as usize] + s[b as usize],
            Instr::Sub(d, a, b) => s[d as usize] = s[a as usize] - s[b as usize],
            Instr::Mul(d, a, b) => s[d as usize] = s[a as usize] * s[b as usize],
            Instr::Div(d, a, b) => s[d as usize] = s[a as usize] / s[b as usize],
            Instr::Powf(d, a, b) => s[d as usize] = s[a as usize].powf(s[b as usize]),
            Instr::Neg(d, a) => s[d as usize] = -s[a as usize],
            Instr::Sqrt(d, a) => s[d as usize] = s[a as usize].sqrt(),
            // robot_trig's, as the generated code and the JIT compute them.
            Instr::Sin(d, a) => s[d as usize] = robot_trig::sin_cos(s[a as usize]).0,
            Instr::Cos(d, a) => s[d as usize] = robot_trig::sin_cos(s[a as usize]).1,
            Instr::Tan(d, a) => s[d as usize] = s[a as usize].tan(),
            Instr::Sign(d, a) => s[d as usize] = super::sign(s[a as usize]),
            Instr::SinCos(ds, dc, a) => {
                let (sn, cs) = robot_trig::sin_cos(s[a as usize]);
                s[ds as usize] = sn;
                s[dc as usize] = cs;
            }
        }
    }
}
