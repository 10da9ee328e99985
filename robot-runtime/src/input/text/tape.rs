//! The compiled form of the torque texts: a straight-line register program over `f64`,
//! evaluated without allocation (see [`super::compile`] for how it is built).
//!
//! Booleans (comparisons, `&&`, `if` conditions) are `1.0` and `0.0`; the compiler only
//! emits instructions whose operands have the types they need, so the evaluation cannot
//! fail.

use std::cell::RefCell;

use nalgebra::SVector;

use crate::dynamics::sign;

/// A register of the program.
pub(super) type Reg = u16;

/// Where a loaded input comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum Input {
    /// The time `t`.
    T,
    /// `q[i]`, 0-based.
    Q(u16),
    /// `qd[i]`, 0-based.
    Qd(u16),
    /// The gravity torque `g[i]`, 0-based.
    G(u16),
}

/// An operation on one value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum Unary {
    Neg,
    Not,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Asinh,
    Acosh,
    Atanh,
    Exp,
    Exp2,
    Ln,
    Log2,
    Log10,
    Sqrt,
    Cbrt,
    Abs,
    Sign,
    Floor,
    Ceil,
    Round,
    IsNan,
    IsFinite,
    IsInfinite,
    IsNormal,
}

/// An operation on two values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(super) enum Binary {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Pow,
    /// `a.log(b)`: the logarithm of `a` to the base `b` (`math::log`).
    Log,
    Atan2,
    Hypot,
    Min,
    Max,
    Eq,
    Ne,
    Gt,
    Lt,
    Ge,
    Le,
    And,
    Or,
}

#[inline(always)]
fn truth(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

impl Unary {
    /// The operation, exactly as evalexpr (or this crate's functions) computes it on a float.
    #[inline]
    pub(super) fn apply(self, x: f64) -> f64 {
        match self {
            Unary::Neg => -x,
            Unary::Not => truth(x == 0.0),
            Unary::Sin => x.sin(),
            Unary::Cos => x.cos(),
            Unary::Tan => x.tan(),
            Unary::Asin => x.asin(),
            Unary::Acos => x.acos(),
            Unary::Atan => x.atan(),
            Unary::Sinh => x.sinh(),
            Unary::Cosh => x.cosh(),
            Unary::Tanh => x.tanh(),
            Unary::Asinh => x.asinh(),
            Unary::Acosh => x.acosh(),
            Unary::Atanh => x.atanh(),
            Unary::Exp => x.exp(),
            Unary::Exp2 => x.exp2(),
            Unary::Ln => x.ln(),
            Unary::Log2 => x.log2(),
            Unary::Log10 => x.log10(),
            Unary::Sqrt => x.sqrt(),
            Unary::Cbrt => x.cbrt(),
            Unary::Abs => x.abs(),
            Unary::Sign => sign(x),
            Unary::Floor => x.floor(),
            Unary::Ceil => x.ceil(),
            Unary::Round => x.round(),
            Unary::IsNan => truth(x.is_nan()),
            Unary::IsFinite => truth(x.is_finite()),
            Unary::IsInfinite => truth(x.is_infinite()),
            Unary::IsNormal => truth(x.is_normal()),
        }
    }
}

impl Binary {
    /// The operation, exactly as evalexpr (or this crate's functions) computes it on floats
    /// (booleans as 1 and 0).
    #[inline]
    pub(super) fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Binary::Add => a + b,
            Binary::Sub => a - b,
            Binary::Mul => a * b,
            Binary::Div => a / b,
            Binary::Rem => a % b,
            Binary::Pow => a.powf(b),
            Binary::Log => a.log(b),
            Binary::Atan2 => a.atan2(b),
            Binary::Hypot => a.hypot(b),
            Binary::Min => a.min(b),
            Binary::Max => a.max(b),
            Binary::Eq => truth(a == b),
            Binary::Ne => truth(a != b),
            Binary::Gt => truth(a > b),
            Binary::Lt => truth(a < b),
            Binary::Ge => truth(a >= b),
            Binary::Le => truth(a <= b),
            Binary::And => truth(a != 0.0 && b != 0.0),
            Binary::Or => truth(a != 0.0 || b != 0.0),
        }
    }
}

/// One instruction: registers in, one register out. The commonest operations have
/// instructions of their own (one dispatch instead of two).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Instr {
    Add {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Sub {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Mul {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    Div {
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    /// `a * b + c`: a product and the sum it is used in (each rounded, as evalexpr does).
    MulAdd {
        dst: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    /// `c + a * b`.
    AddMul {
        dst: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    /// `a * b - c`.
    MulSub {
        dst: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    /// `c - a * b`.
    SubMul {
        dst: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    Neg {
        dst: Reg,
        a: Reg,
    },
    Sin {
        dst: Reg,
        a: Reg,
    },
    Cos {
        dst: Reg,
        a: Reg,
    },
    Unary {
        op: Unary,
        dst: Reg,
        a: Reg,
    },
    Binary {
        op: Binary,
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    /// `if(cond, a, b)` (evalexpr evaluates both branches too).
    Select {
        dst: Reg,
        cond: Reg,
        a: Reg,
        b: Reg,
    },
}

impl Instr {
    /// `dst = op(a)`.
    pub(super) fn unary(op: Unary, dst: Reg, a: Reg) -> Instr {
        match op {
            Unary::Neg => Instr::Neg { dst, a },
            Unary::Sin => Instr::Sin { dst, a },
            Unary::Cos => Instr::Cos { dst, a },
            _ => Instr::Unary { op, dst, a },
        }
    }

    /// `dst = op(a, b)`.
    pub(super) fn binary(op: Binary, dst: Reg, a: Reg, b: Reg) -> Instr {
        match op {
            Binary::Add => Instr::Add { dst, a, b },
            Binary::Sub => Instr::Sub { dst, a, b },
            Binary::Mul => Instr::Mul { dst, a, b },
            Binary::Div => Instr::Div { dst, a, b },
            _ => Instr::Binary { op, dst, a, b },
        }
    }

    /// Every register the instruction names.
    fn registers(&self) -> Vec<Reg> {
        match *self {
            Instr::Add { dst, a, b }
            | Instr::Sub { dst, a, b }
            | Instr::Mul { dst, a, b }
            | Instr::Div { dst, a, b }
            | Instr::Binary { dst, a, b, .. } => vec![dst, a, b],
            Instr::MulAdd { dst, a, b, c }
            | Instr::AddMul { dst, a, b, c }
            | Instr::MulSub { dst, a, b, c }
            | Instr::SubMul { dst, a, b, c } => vec![dst, a, b, c],
            Instr::Neg { dst, a }
            | Instr::Sin { dst, a }
            | Instr::Cos { dst, a }
            | Instr::Unary { dst, a, .. } => vec![dst, a],
            Instr::Select { dst, cond, a, b } => vec![dst, cond, a, b],
        }
    }
}

/// Most registers of a program that runs on the stack (a power of two).
const SMALL: usize = 32;

thread_local! {
    /// Registers of larger programs, one buffer per thread, grown once.
    static SCRATCH: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// The register file of one evaluation.
trait Registers {
    fn get(&self, r: Reg) -> f64;
    fn set(&mut self, r: Reg, v: f64);
}

impl<const R: usize> Registers for [f64; R] {
    #[inline(always)]
    fn get(&self, r: Reg) -> f64 {
        // Every register is below the program's size (checked when it is built), which is
        // at most R (a power of two) here: the mask only spares the bounds check.
        self[usize::from(r) % R]
    }
    #[inline(always)]
    fn set(&mut self, r: Reg, v: f64) {
        self[usize::from(r) % R] = v;
    }
}

impl Registers for [f64] {
    #[inline(always)]
    fn get(&self, r: Reg) -> f64 {
        self[usize::from(r)]
    }
    #[inline(always)]
    fn set(&mut self, r: Reg, v: f64) {
        self[usize::from(r)] = v;
    }
}

/// A compiled set of torque texts: every joint's torque in a register at the end.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Tape {
    /// The register file before an evaluation: the constants in their registers, zero in
    /// the others (copied whole for a large program).
    initial: Vec<f64>,
    /// The first [`SMALL`] registers of `initial`, zero beyond (small programs copy a
    /// prefix of this, of fixed size).
    small: [f64; SMALL],
    /// The inputs, each loaded into its register first: (register, (source, index)) with
    /// the sources t, q, qd, g.
    loads: Vec<(Reg, (u8, u16))>,
    /// The instructions, in order.
    code: Vec<Instr>,
    /// The register of each joint's torque (a joint left to evalexpr gets one holding 0).
    outputs: Vec<Reg>,
}

impl Tape {
    /// A program over the registers `initial`; panics if a register is outside them (a
    /// compiler bug).
    pub(super) fn new(
        initial: Vec<f64>,
        loads: Vec<(Reg, Input)>,
        code: Vec<Instr>,
        outputs: Vec<Reg>,
    ) -> Self {
        let size = initial.len();
        let ok = |r: Reg| usize::from(r) < size;
        let fine = loads.iter().all(|&(r, _)| ok(r))
            && outputs.iter().all(|&r| ok(r))
            && code.iter().all(|i| i.registers().into_iter().all(ok));
        assert!(fine, "torque tape: a register beyond the program's {size}");
        let mut small = [0.0; SMALL];
        let prefix = size.min(SMALL);
        small[..prefix].copy_from_slice(&initial[..prefix]);
        let loads = loads
            .into_iter()
            .map(|(r, input)| {
                let source = match input {
                    Input::T => (0, 0),
                    Input::Q(i) => (1, i),
                    Input::Qd(i) => (2, i),
                    Input::G(i) => (3, i),
                };
                (r, source)
            })
            .collect();
        Tape {
            initial,
            small,
            loads,
            code,
            outputs,
        }
    }

    /// A program giving 0 for each of `joints` joints.
    pub(super) fn zeros(joints: usize) -> Self {
        Tape::new(vec![0.0], Vec::new(), Vec::new(), vec![0; joints])
    }

    /// Number of instructions.
    #[cfg(test)]
    pub(super) fn len(&self) -> usize {
        self.code.len()
    }

    /// Whether the program runs on the stack ([`Tape::eval_small`]).
    #[inline]
    pub(super) fn is_small(&self) -> bool {
        self.initial.len() <= SMALL
    }

    /// Evaluates a program that [`is_small`](Tape::is_small) (any other gives zeros): each
    /// joint's torque (0 for the joints left to evalexpr).
    #[inline]
    pub(super) fn eval_small<const N: usize>(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        g: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        // The smallest register file that holds the program, as it starts.
        match self.initial.len() {
            0..=8 => self.run_small::<8, N>(t, q, qd, g),
            9..=16 => self.run_small::<16, N>(t, q, qd, g),
            17..=SMALL => self.run_small::<SMALL, N>(t, q, qd, g),
            _ => SVector::zeros(),
        }
    }

    #[inline(always)]
    fn run_small<const R: usize, const N: usize>(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        g: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let mut regs = [0.0; R];
        regs.copy_from_slice(&self.small[..R]);
        self.run(&mut regs, t, q, qd, g)
    }

    /// Evaluates any program (a large one in the thread's buffer).
    pub(super) fn eval<const N: usize>(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        g: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        if self.is_small() {
            return self.eval_small(t, q, qd, g);
        }
        SCRATCH.with(|scratch| {
            let mut regs = scratch.borrow_mut();
            regs.clear();
            regs.extend_from_slice(&self.initial);
            self.run(regs.as_mut_slice(), t, q, qd, g)
        })
    }

    #[inline(always)]
    fn run<R: Registers + ?Sized, const N: usize>(
        &self,
        regs: &mut R,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        g: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        assert_eq!(self.outputs.len(), N, "torque tape of another arm size");
        // The inputs by (source, index), read without a branch per input.
        let time = [t];
        let sources: [&[f64]; 4] = [&time, q.as_slice(), qd.as_slice(), g.as_slice()];
        for &(r, (source, i)) in &self.loads {
            regs.set(r, sources[usize::from(source) % 4][usize::from(i)]);
        }
        for instr in &self.code {
            match *instr {
                Instr::Add { dst, a, b } => regs.set(dst, regs.get(a) + regs.get(b)),
                Instr::Sub { dst, a, b } => regs.set(dst, regs.get(a) - regs.get(b)),
                Instr::Mul { dst, a, b } => regs.set(dst, regs.get(a) * regs.get(b)),
                Instr::Div { dst, a, b } => regs.set(dst, regs.get(a) / regs.get(b)),
                Instr::MulAdd { dst, a, b, c } => {
                    regs.set(dst, regs.get(a) * regs.get(b) + regs.get(c));
                }
                Instr::AddMul { dst, a, b, c } => {
                    regs.set(dst, regs.get(c) + regs.get(a) * regs.get(b));
                }
                Instr::MulSub { dst, a, b, c } => {
                    regs.set(dst, regs.get(a) * regs.get(b) - regs.get(c));
                }
                Instr::SubMul { dst, a, b, c } => {
                    regs.set(dst, regs.get(c) - regs.get(a) * regs.get(b));
                }
                Instr::Neg { dst, a } => regs.set(dst, -regs.get(a)),
                Instr::Sin { dst, a } => regs.set(dst, regs.get(a).sin()),
                Instr::Cos { dst, a } => regs.set(dst, regs.get(a).cos()),
                Instr::Unary { op, dst, a } => regs.set(dst, op.apply(regs.get(a))),
                Instr::Binary { op, dst, a, b } => {
                    let v = op.apply(regs.get(a), regs.get(b));
                    regs.set(dst, v);
                }
                Instr::Select { dst, cond, a, b } => {
                    let v = if regs.get(cond) != 0.0 {
                        regs.get(a)
                    } else {
                        regs.get(b)
                    };
                    regs.set(dst, v);
                }
            }
        }
        // (`std::array::from_fn` lets the compiler keep a small arm's torques in registers;
        // nalgebra's `from_fn` goes through memory.)
        SVector::from(std::array::from_fn(|i| regs.get(self.outputs[i])))
    }
}
