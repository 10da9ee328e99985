//! Numeric evaluation of canonical expressions.

use super::{Angle, Expr, Freq, Var};
use std::collections::HashMap;

/// Values of every variable an expression may contain.
#[derive(Clone, Debug, Default)]
pub struct EvalContext {
    /// Value of each symbol (`Var::Param` id): parameters and derived constants.
    pub params: Vec<f64>,
    /// Value of each constant angle (`Angle::Const` id).
    pub const_angles: Vec<f64>,
    /// Joint positions (angles for revolute joints), 0-based.
    pub q: Vec<f64>,
    /// Joint velocities, 0-based.
    pub qd: Vec<f64>,
}

/// MATLAB's `sign` with sign(0) = sign(-0) = 0 (`+0.0` for both) and NaN staying the same
/// NaN, as the runtime's `sign`: Rust's `f64::signum(0.0)` is 1.
pub fn sign(x: f64) -> f64 {
    // The runtime's `robot_runtime::sign`, bit for bit (neither crate depends on the other;
    // the root crate's tests/sign.rs holds the two together).
    let s = f64::from(u8::from(x > 0.0)) - f64::from(u8::from(x < 0.0));
    if x.is_nan() { x } else { s }
}

impl EvalContext {
    fn angle(&self, a: Angle) -> f64 {
        match a {
            Angle::Joint(i) => self.q[i as usize],
            Angle::Const(i) => self.const_angles[i as usize],
        }
    }

    fn var(&self, v: Var) -> f64 {
        match v {
            Var::Param(i) => self.params[i as usize],
            Var::Q(i) => self.q[i as usize],
            Var::Qd(i) => self.qd[i as usize],
            Var::Sgn(i) => sign(self.qd[i as usize]),
        }
    }

    /// The angle `k . phi`.
    pub fn freq(&self, k: &Freq) -> f64 {
        k.iter().map(|&(a, c)| c as f64 * self.angle(a)).sum()
    }
}

/// Caches `sin_cos` of each angle combination across the entries of one evaluation.
#[derive(Default)]
pub struct TrigCache {
    map: HashMap<Freq, (f64, f64)>,
}

impl TrigCache {
    fn get(&mut self, ctx: &EvalContext, k: &Freq) -> (f64, f64) {
        if let Some(v) = self.map.get(k) {
            return *v;
        }
        let v = ctx.freq(k).sin_cos();
        self.map.insert(k.clone(), v);
        v
    }
}

impl Expr {
    /// Evaluates at one point.
    pub fn eval(&self, ctx: &EvalContext) -> f64 {
        self.eval_cached(ctx, &mut TrigCache::default())
    }

    /// The sum of the magnitudes of the terms at one point: the scale that rounding errors
    /// of any evaluation are relative to (entries that cancel to near zero have it large).
    pub fn magnitude(&self, ctx: &EvalContext) -> f64 {
        let mut cache = TrigCache::default();
        let mut sum = 0.0;
        for (k, c) in self.terms() {
            let mut t = c.to_f64().abs();
            for &(v, e) in &k.monomial {
                t *= ctx.var(v).powi(e as i32).abs();
            }
            if !k.angles.is_empty() {
                let (s, co) = cache.get(ctx, &k.angles);
                t *= if k.is_sine { s } else { co }.abs();
            }
            sum += t;
        }
        sum
    }

    /// Evaluates at one point, sharing trigonometric values through `cache` (which must
    /// only be used with the same `ctx`).
    pub fn eval_cached(&self, ctx: &EvalContext, cache: &mut TrigCache) -> f64 {
        let mut sum = 0.0;
        for (k, c) in self.terms() {
            let mut t = c.to_f64();
            for &(v, e) in &k.monomial {
                t *= ctx.var(v).powi(e as i32);
            }
            if !k.angles.is_empty() {
                let (s, co) = cache.get(ctx, &k.angles);
                t *= if k.is_sine { s } else { co };
            }
            sum += t;
        }
        sum
    }
}
