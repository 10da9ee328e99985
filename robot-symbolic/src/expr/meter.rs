//! A work budget for expression arithmetic: [`metered`] runs a computation and gives up as
//! soon as it has done more than a given amount of work.
//!
//! Every canonical sum operation charges the terms it touches: a product of sums of `a`
//! and `b` terms charges `a * b` (the term products it forms, each a merge of angle
//! combinations and monomials and a rational multiplication), a sum, a scaling, a
//! derivative or a linear combination the terms it reads. That is what a derivation's
//! time and memory are made of, so a budget in these units is a deterministic bound on
//! both, independent of the machine and its load (see
//! [`crate::codegen::budget::UNITS_PER_SECOND`] for the rate on the project's machine).
//!
//! Once the budget is exhausted, every further operation of the computation returns zero
//! without working, so the computation runs to its end quickly on zeros; [`metered`] then
//! discards its result. Meters are per thread and nest: an inner meter also charges the
//! outer one and never allows more than the outer one has left.

use std::cell::Cell;

thread_local! {
    /// The innermost active meter of this thread: (units used, limit, exhausted).
    static METER: Cell<Option<State>> = const { Cell::new(None) };
}

#[derive(Clone, Copy, Debug)]
struct State {
    used: u64,
    limit: u64,
    exhausted: bool,
}

/// What a metered computation did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Metered<T> {
    /// The computation's result, `None` when it ran out of budget (its result is then
    /// made of zeros and meaningless).
    pub result: Option<T>,
    /// Work done, in units (see the module documentation); more than the limit when the
    /// budget ran out (the charge that exhausted it is included).
    pub used: u64,
}

/// Restores the outer meter when a metered computation ends, also by a panic.
struct Restore {
    outer: Option<State>,
}

impl Drop for Restore {
    fn drop(&mut self) {
        let inner = METER.with(Cell::get);
        let outer = self.outer.map(|mut o| {
            if let Some(i) = inner {
                o.used = o.used.saturating_add(i.used);
                o.exhausted |= o.used > o.limit;
            }
            o
        });
        METER.with(|m| m.set(outer));
    }
}

/// Runs `f` with at most `limit` units of expression work (see the module documentation).
pub fn metered<T>(limit: u64, f: impl FnOnce() -> T) -> Metered<T> {
    let outer = METER.with(Cell::get);
    let limit = match outer {
        Some(o) => limit.min(o.limit.saturating_sub(o.used)),
        None => limit,
    };
    let restore = Restore { outer };
    METER.with(|m| {
        m.set(Some(State {
            used: 0,
            limit,
            exhausted: outer.is_some_and(|o| o.exhausted),
        }))
    });
    let result = f();
    let state = METER.with(Cell::get).expect("the meter set above");
    drop(restore);
    Metered {
        result: (!state.exhausted).then_some(result),
        used: state.used,
    }
}

/// Charges `units` of work to the current meter, if any; false once its budget is
/// exhausted (the caller then returns zero instead of working).
#[inline]
pub(crate) fn charge(units: usize) -> bool {
    METER.with(|m| match m.get() {
        None => true,
        Some(mut s) => {
            if s.exhausted {
                return false;
            }
            s.used = s.used.saturating_add(units as u64);
            s.exhausted = s.used > s.limit;
            m.set(Some(s));
            !s.exhausted
        }
    })
}

/// Whether the current meter's budget is exhausted (false outside [`metered`]).
pub fn exhausted() -> bool {
    METER.with(|m| m.get().is_some_and(|s| s.exhausted))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Angle, Expr, Var};

    fn sum(n: usize) -> Expr {
        let mut e = Expr::zero();
        for i in 0..n {
            e += &Expr::cos(vec![(Angle::Joint(i as u16), 1)], 0);
        }
        e
    }

    #[test]
    fn unmetered_work_is_free_and_exact() {
        assert!(charge(usize::MAX));
        let (a, b) = (sum(4), sum(5));
        let r = metered(u64::MAX, || a.mul(&b));
        assert_eq!(r.used, 20);
        assert_eq!(r.result, Some(a.mul(&b)));
    }

    #[test]
    fn an_exhausted_budget_stops_the_work_and_discards_the_result() {
        let (a, b) = (sum(10), sum(10));
        let r = metered(150, || {
            let p = a.mul(&b); // 100 units
            let q = p.mul(&b); // would be 10 * |p| units: over
            assert!(exhausted());
            assert!(q.is_zero());
            assert!(p.mul(&a).is_zero());
            q
        });
        assert_eq!(r.result, None);
        assert!(r.used > 150);
        assert!(!exhausted());
    }

    #[test]
    fn meters_nest_and_charge_the_outer_one() {
        let x = Expr::var(Var::Qd(0));
        let (a, b) = (sum(3), sum(3));
        let outer = metered(100, || {
            let inner = metered(1_000, || a.mul(&b));
            assert_eq!(inner.used, 9);
            let _ = x.mul(&a);
            // The outer meter has 100 - 9 - 3 = 88 left: an inner one gets no more.
            let big = metered(1_000, || sum(10).mul(&sum(10)));
            assert_eq!(big.result, None);
            assert!(exhausted());
        });
        assert_eq!(outer.result, None);
    }
}
