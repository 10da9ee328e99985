//! Issue 11: `--tau` texts of any shape (random bytes, deep nesting, long sums, runs of
//! signs) are parsed or refused with a clear error, without a panic, a stack overflow or
//! quadratic time; the error shows only the start of a long text.

use proptest::prelude::*;
use robot_runtime::ExprTorque;
use std::time::{Duration, Instant};

fn exercise(text: &str) -> Duration {
    let start = Instant::now();
    if let Err(e) = ExprTorque::<2>::parse(&[text, "0"]) {
        let msg = e.to_string();
        assert!(
            msg.len() < 400,
            "{} bytes of message for {} bytes of text",
            msg.len(),
            text.len()
        );
    }
    start.elapsed()
}

#[test]
fn the_issues_repros_are_clear_errors() {
    let cases = [
        (vec!["0"; 40_000].join("+"), "the limit is"),
        (
            format!("{}0{}", "(".repeat(60_000), ")".repeat(60_000)),
            "the limit is",
        ),
        (format!("{}1", "-".repeat(120_000)), "the limit is"),
        (
            format!("{}0{}", "(".repeat(65), ")".repeat(65)),
            "nested more than 64",
        ),
        (vec!["0"; 1_002].join("+"), "more than 1000 operators"),
        (format!("{}1", "-".repeat(9)), "signs in a row"),
    ];
    for (text, phrase) in cases {
        let start = Instant::now();
        let err = ExprTorque::<2>::parse(&[text.as_str(), "0"]).expect_err("refused");
        let msg = err.to_string();
        assert!(msg.contains(phrase), "`{msg}` lacks `{phrase}`");
        assert!(msg.len() < 400, "{msg}");
        assert!(start.elapsed() < Duration::from_secs(1));
    }
}

#[test]
fn texts_at_the_limits_evaluate() {
    let sum = vec!["q1"; 1_000].join("+");
    let nested = format!("{}q1{}", "(".repeat(64), ")".repeat(64));
    let calls = format!("{}q1{}", "sin(".repeat(64), ")".repeat(64));
    let pows = vec!["1"; 1_000].join("^");
    for text in [sum, nested, calls, pows, "- - - - - - - -1".to_owned()] {
        let tau = ExprTorque::<2>::parse(&[text.as_str(), "0"]);
        assert!(
            tau.is_ok(),
            "{}: {:?}",
            &text[..text.len().min(40)],
            tau.err()
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        exercise(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn random_token_soup_never_panics(
        parts in prop::collection::vec(
            prop::sample::select(vec![
                "t", "q1", "qd2", "pi", "e", "sin(", "atan2(", "if(", "min(", "(", ")", ",", "+",
                "-", "*", "/", "%", "^", "!", "==", "<", "&&", "1", "0.5", "1e308", "\"s\"", ";",
                "=", " ",
            ]),
            0..120,
        )
    ) {
        let text = parts.concat();
        let took = exercise(&text);
        prop_assert!(took < Duration::from_secs(2), "`{}` took {:?}", text, took);
    }

    #[test]
    fn repeated_units_take_bounded_time(
        unit in prop::sample::select(vec!["(", "-", "0+", "q1*", "sin(", "-(", "!", "2^"]),
        reps in 1_usize..50_000,
    ) {
        let close = if unit.ends_with('(') { ")".repeat(reps) } else { String::new() };
        let text = unit.repeat(reps) + "1" + &close;
        let took = exercise(&text);
        prop_assert!(took < Duration::from_secs(2), "{} x `{}` took {:?}", reps, unit, took);
    }
}
