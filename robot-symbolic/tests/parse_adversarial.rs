//! Issue 11: the model-file expression parser, the state-expression parser and the model
//! loader take any text (random bytes, deep nesting, long chains) without a panic, a stack
//! overflow or quadratic time; and what they accept lowers without recursing too deep.

use proptest::prelude::*;
use robot_symbolic::lowering::lower_model;
use robot_symbolic::model::{MAX_TREE_DEPTH, Model, PExpr};
use robot_symbolic::{Expr, ParamMode};
use std::time::{Duration, Instant};

const LECTURE: &str = include_str!("../../models/planar_2r.toml");

/// Checks one expression text in every parser; returns how long that took.
fn exercise(text: &str) -> Duration {
    let start = Instant::now();
    if let Ok(e) = PExpr::parse(text) {
        // Evaluating, printing and re-parsing what was accepted must be fine too.
        let _ = e.eval(&|_| Some(0.5));
        let printed = e.to_string();
        assert!(PExpr::parse(&printed).is_ok(), "printed `{printed}`");
    }
    let loaded = Model::parse(LECTURE, "m.toml").expect("the lecture's model");
    let _ = Expr::parse(text, &loaded_symbols(&loaded.model));
    let src = LECTURE.replacen("a = \"a1\"", &format!("a = {}", toml_string(text)), 1);
    if let Ok(m) = Model::parse(&src, "m.toml") {
        let _ = lower_model(&m.model, &ParamMode::Symbolic);
    }
    start.elapsed()
}

fn loaded_symbols(model: &Model) -> robot_symbolic::Symbols {
    lower_model(model, &ParamMode::Symbolic)
        .expect("lowers")
        .symbols
}

fn toml_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || c == '\u{7f}' => {
                out.push_str(&format!("\\u{:04x}", c as u32))
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[test]
fn adversarial_shapes_are_results_or_errors_in_linear_time() {
    let n = 60_000;
    let shapes = [
        format!("{}a1{}", "(".repeat(n), ")".repeat(n)),
        format!("{}a1", "-".repeat(2 * n)),
        format!("{}a1", "+".repeat(2 * n)),
        vec!["a1/30000"; 30_000].join(" + "),
        vec!["a1"; 30_000].join(" - "),
        vec!["a1"; 30_000].join("*"),
        vec!["a1"; 30_000].join("/"),
        vec!["a1"; 5_000].join("^"),
        format!("{}a1{}", "sin(".repeat(n), ")".repeat(n)),
        format!("{}1", "(a1+".repeat(n)),
        format!("({})^2", vec!["a1"; 20_000].join("+")),
        // Parentheses around long chains: the tree depth limit, not the stack, stops it.
        (0..300).fold("a1".to_owned(), |acc, _| {
            format!("({acc})*a1*a1*a1*a1*a1*a1*a1*a1")
        }),
    ];
    for text in &shapes {
        let took = exercise(text);
        assert!(
            took < Duration::from_secs(20),
            "{} bytes took {took:?}",
            text.len()
        );
    }
}

#[test]
fn long_chains_become_shallow_trees() {
    let sum = vec!["a"; 30_000].join(" + ");
    let e = PExpr::parse(&sum).expect("a long sum parses");
    assert_eq!(e.eval(&|_| Some(1.0)), Ok(30_000.0));
    let mixed = (0..30_000)
        .map(|i| if i % 3 == 0 { "- a" } else { "+ a" })
        .collect::<String>();
    let e = PExpr::parse(&mixed).expect("a long mixed sum parses");
    assert_eq!(e.eval(&|_| Some(1.0)), Ok(10_000.0));
    let quot = format!("8{}", "/2*2".repeat(10_000));
    let e = PExpr::parse(&quot).expect("a long product parses");
    assert_eq!(e.eval(&|_| None), Ok(8.0));
    // Nesting that is not a chain still has the tree depth limit.
    let deep = (0..MAX_TREE_DEPTH).fold("a".to_owned(), |acc, _| format!("a^({acc})"));
    assert!(PExpr::parse(&deep).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes).into_owned();
        exercise(&text);
    }

    #[test]
    fn random_expression_text_never_panics(
        parts in prop::collection::vec(
            prop::sample::select(vec![
                "a1", "m2", "pi", "q1", "qd2", "sign(", "sin(", "cos(", "sqrt(", "(", ")",
                "+", "-", "*", "/", "^", "2", "0.5", "1e3", "1e999", "0", " ", ",", ".",
            ]),
            0..200,
        )
    ) {
        let text: String = parts.concat();
        let took = exercise(&text);
        prop_assert!(took < Duration::from_secs(5), "`{}` took {:?}", text, took);
    }

    #[test]
    fn time_grows_linearly_with_repetition(
        unit in prop::sample::select(vec!["(", "-", "a1+", "a1*", "sin(", "(a1)^", "-(", "+("]),
        reps in 1_000_usize..20_000,
    ) {
        let text = unit.repeat(reps) + "a1" + &")".repeat(if unit.contains('(') { reps } else { 0 });
        let took = exercise(&text);
        // ~1 us per byte is generous; quadratic behaviour at 20,000 repetitions is seconds.
        prop_assert!(took < Duration::from_millis(200) + Duration::from_micros(20 * text.len() as u64),
            "{} x `{}` took {:?}", reps, unit, took);
    }
}
