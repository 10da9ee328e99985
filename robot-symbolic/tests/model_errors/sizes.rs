//! Issue 18: exact constants have a size bound. A product of thousands of decimals, a power
//! of a power, a number of thousands of digits is an error at its line and column, never a
//! derivation that takes minutes or does not end; deep nesting is an error, not a stack
//! overflow. A hang guard (not a timing test): each file must be answered within 30 s.

use super::*;
use robot_symbolic::lowering::{CanonicalLowering, LowerError, ParamMode};
use std::sync::mpsc;
use std::time::Duration;

/// Runs `f` on a thread of its own; fails if it has not answered within 30 s.
fn within_30_s<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(30))
        .expect("no answer within 30 s: a hang")
}

/// A one-joint model whose `key` is `value` (a string); `a` is on line 10, `alpha` on 11, `d`
/// on 12, `theta` on 13, `mass` on 14.
fn model_with(key: &str, value: &str) -> String {
    let v = |k: &str, default: &str| {
        if k == key {
            format!("\"{value}\"")
        } else {
            default.to_owned()
        }
    };
    format!(
        "name = \"t\"\ndh = \"standard\"\ngravity = [0, \"-g\", 0]\n[parameters]\nm = 1.0\nl = 0.5\ng = 9.81\n[[joints]]\ntype = \"revolute\"\na = {}\nalpha = {}\nd = {}\ntheta = {}\nmass = {}\n",
        v("a", "\"l\""),
        v("alpha", "0"),
        v("d", "0"),
        v("theta", "0"),
        v("mass", "\"m\""),
    )
}

/// The line of `key` in [`model_with`]'s file.
fn line_of(key: &str) -> usize {
    10 + ["a", "alpha", "d", "theta", "mass"]
        .iter()
        .position(|k| *k == key)
        .expect("a key of the joint")
}

#[track_caller]
fn too_large(key: &str, value: &str, phrase: &str) {
    let src = model_with(key, value);
    let all = within_30_s(move || errors(&src));
    // A parameter the expression no longer uses is a warning beside the error.
    let errs: Vec<Diagnostic> = all
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .cloned()
        .collect();
    assert_eq!(errs.len(), 1, "{}", render(&all));
    assert_at(&errs[0], line_of(key), key.len() + 4, phrase);
    assert!(
        errs[0].message.len() < 400,
        "the message echoes the expression: {} bytes",
        errs[0].message.len()
    );
}

#[test]
fn long_products_of_decimals_are_errors_at_their_position() {
    for n in [5_000, 50_000] {
        let prod = vec!["1.0000001"; n].join("*");
        too_large(
            "a",
            &prod,
            "`a` of joint 1: exact constant too large (over 1000 digits)",
        );
        // Mixed with a parameter, in another quantity.
        too_large(
            "mass",
            &format!("m*{prod}"),
            "`mass` of joint 1: exact constant too large",
        );
    }
    let sum: Vec<String> = (1..3000).map(|k| format!("1/{}", 2 * k + 1)).collect();
    too_large("d", &sum.join(" + "), "write it as a decimal number");
}

#[test]
fn powers_are_sized_before_they_are_computed() {
    for p in [
        "(1.0000001^64)^64",
        "((1.0000001^64)^64)^64",
        "(((1.1^64)^64)^64)^64",
        "((l + 1.0000001)^64)^64",
    ] {
        too_large("a", p, "exact constant too large");
    }
    // An angle goes through the exact multiples of pi.
    too_large(
        "alpha",
        "pi*((1.0000001^64)^64)^64",
        "exact constant too large",
    );
    too_large(
        "theta",
        "sin(((1.0000001^64)^64)^64)",
        "exact constant too large",
    );
    // Beyond the exact exponents, a power is a number like any other: too large to be finite.
    too_large("a", "1.1^100000", "is not finite");
}

#[test]
fn a_number_of_thousands_of_digits_is_an_error() {
    let long = format!("0.{}", "3".repeat(10_000));
    too_large("a", &long, "has over 1000 digits: write it with fewer");
    // As a plain TOML float it is an f64 already: no exact constant of that size.
    let src = model_with("a", "l").replace("a = \"l\"", &format!("a = {long}"));
    let loaded = within_30_s(move || Model::parse(&src, "t.toml"));
    assert!(loaded.is_ok(), "{:?}", loaded.err());
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let deep = format!("{}l{}", "(".repeat(100_000), ")".repeat(100_000));
    let src = model_with("a", &deep);
    let errs = within_30_s(move || errors(&src));
    assert_eq!(errs.len(), 1, "{}", render(&errs));
    // At the parenthesis one level too deep: `a = "` and 200 of them before it.
    assert_at(&errs[0], 10, 5 + 1 + 200, "nested more than 200 levels");
    assert!(errs[0].message.len() < 400, "{}", errs[0].message.len());
}

#[test]
fn constants_within_the_bound_load() {
    let prod = vec!["1.0000001"; 100].join("*");
    for value in [prod.as_str(), "1.0000001^64", "(l + 0.4318)^64", "1e-300*m"] {
        let src = model_with("a", value);
        Model::parse(&src, "t.toml").unwrap_or_else(|e| panic!("{value}: {e}"));
    }
}

#[test]
fn the_lowering_bounds_exact_constants_it_is_given_directly() {
    let src = model_with("a", "l");
    let model = Model::parse(&src, "t.toml").expect("loads").model;
    let mut lowering = CanonicalLowering::new(&model, &ParamMode::Symbolic).expect("lowering");
    let prod = vec!["1.0000001"; 5000].join("*");
    for text in [
        prod.as_str(),
        "((1.0000001^64)^64)^64",
        "cos(((1.0000001^64)^64)^64)",
    ] {
        let e = PExpr::parse(text).expect("parses");
        match lowering.scalar(&e) {
            Err(LowerError::TooLarge(e)) => {
                assert!(e.to_string().contains("over 1000 digits"), "{e}")
            }
            other => panic!("{text}: {other:?}"),
        }
    }
}
