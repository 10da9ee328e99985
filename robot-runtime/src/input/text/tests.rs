//! The compiled program against evalexpr's tree: the same bits for every text it compiles.

use super::*;
use proptest::prelude::*;

#[test]
fn every_listed_function_is_handled() {
    for name in FUNCTIONS {
        let r = call_math(name, &Value::Float(0.5));
        assert!(
            !matches!(r, Err(EvalexprError::FunctionIdentifierNotFound(_))),
            "{name}"
        );
    }
}

/// The value of joint `i`'s text by evalexpr's tree, as the uncompiled path computes it.
fn by_tree<const N: usize>(
    input: &ExprTorque<N>,
    i: usize,
    (t, q, qd, g): (f64, &SVector<f64, N>, &SVector<f64, N>, &SVector<f64, N>),
) -> Result<f64, String> {
    let ctx = VarContext::<N> {
        t: Value::Float(t),
        q: std::array::from_fn(|k| Value::Float(q[k])),
        qd: std::array::from_fn(|k| Value::Float(qd[k])),
        g: std::array::from_fn(|k| Value::Float(g[k])),
    };
    match input.exprs[i].tree.eval_with_context(&ctx) {
        Ok(Value::Float(x)) => Ok(x),
        other => Err(format!("{other:?}")),
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// `(t, q, qd, g)`.
type State = (f64, SVector<f64, 2>, SVector<f64, 2>, SVector<f64, 2>);

/// States with zeros of both signs, negative and large values, and a NaN.
fn states() -> Vec<State> {
    let v = |a: f64, b: f64| SVector::<f64, 2>::new(a, b);
    vec![
        (0.0, v(0.0, 0.0), v(0.0, 0.0), v(0.0, 0.0)),
        (0.5, v(-0.0, 0.25), v(1.5, -2.0), v(3.0, -1.0)),
        (2.0, v(-0.7, 1e300), v(-0.0, 0.3), v(-4.5, 0.0)),
        (1.0, v(3.0, -1e-310), v(f64::NAN, 7.0), v(1.0, 2.0)),
        (
            -1.0,
            v(f64::INFINITY, 0.5),
            v(0.75, f64::NEG_INFINITY),
            v(0.0, -0.0),
        ),
    ]
}

/// Checks that both texts are compiled and give the tree's bits at every state.
fn agrees(texts: [&str; 2]) {
    let input = ExprTorque::<2>::parse(&texts).unwrap_or_else(|e| panic!("{texts:?}: {e}"));
    assert!(
        input.by_tree.is_empty(),
        "{texts:?}: joints {:?} not compiled",
        input.by_tree
    );
    for (t, q, qd, g) in states() {
        let tau = input.tape.eval(t, &q, &qd, &g);
        for (i, text) in texts.iter().enumerate() {
            let want = by_tree(&input, i, (t, &q, &qd, &g)).unwrap();
            assert!(
                same(tau[i], want),
                "`{text}` at t = {t}, q = {q:?}, qd = {qd:?}: tape {} tree {want}",
                tau[i]
            );
        }
    }
}

#[test]
fn compiled_texts_give_the_trees_values_bit_for_bit() {
    let cases = [
        "2*sin(t) - 0.5*qd1",
        "1/2 + 7/2*2 - 2^3^2 + 7 % 4 - -1/4",
        "-q1 % 0.3 + qd2 % -0.7 + q1^qd1",
        "pi*e + t/0 + 0*-1 + -(0)",
        "sin(q1) + cos(q2) + tan(qd1) + asin(q1) + acos(q2) + atan(qd2)",
        "atan2(q1, qd2) + sinh(q1) + cosh(qd1) + tanh(q2) + exp(qd2)",
        "ln(q1) + log(q2) + log2(qd1) + log10(qd2) + sqrt(q1) + cbrt(qd1)",
        "abs(qd1) + sign(q1) + sign(qd1) + floor(q2) + ceil(qd2) + round(q1 * 3)",
        "min(q1, qd1, t) + max(q2) + min(3, 1, 2) + max(q1, 5) + pow(q1, qd2) + hypot(q1, q2)",
        "math::sin(t) + math::cos(q1) + math::tan(q2) + math::asin(q1) + math::acos(qd1)",
        "math::atan(q1) + math::atan2(q1, q2) + math::sinh(t) + math::cosh(t) + math::tanh(t)",
        "math::asinh(q1) + math::acosh(qd1) + math::atanh(q2) + math::exp(t) + math::exp2(q1)",
        "math::ln(q1) + math::log(q2, 3) + math::log2(q1) + math::log10(qd2) + math::sqrt(t)",
        "math::cbrt(q1) + math::hypot(t, q1) + math::pow(q2, 2) + math::abs(qd1)",
        "if(math::is_nan(qd1), 1, 0) + if(math::is_finite(q1), 2, 0) + if(math::is_infinite(q1), 4, 0) + if(math::is_normal(q2), 8, 0)",
        "if(t > 1, 1, 0) + if(q1 < qd1, 2, 0) + if(q2 >= 0.25, 4, 0) + if(qd2 <= -2, 8, 0)",
        "if(q1 == q1, 1, 0) + if(q1 != qd1, 2, 0) + if(true == (t > 0), 4, 0) + if(!(t == 1), 8, 0)",
        "if(q1 > 0 && qd1 < 0 || !(t == 1), sin(t), cos(t))",
        "if(if(t > 0, true, false), q1, qd1) + if(false, 1, t)",
        "g1 + 2*g2 - q1*g1",
        "q1*1.01 + q1*1.02 + q1*1.03 + q1*1.04 + q1*1.05 + q1*1.06 + q1*1.07 + q1*1.08 \
         + q1*1.09 + q1*1.10 + q1*1.11 + q1*1.12 + q1*1.13 + q1*1.14 + q1*1.15 + q1*1.16 \
         + q1*1.17 + q1*1.18 + q1*1.19 + q1*1.20 + q1*1.21 + q1*1.22 + q1*1.23 + q1*1.24 \
         + q1*1.25 + q1*1.26 + q1*1.27 + q1*1.28 + q1*1.29 + q1*1.30 + q1*1.31 + q1*1.32",
        "q1*qd1 + t - (t + q1*qd1) + (q1*qd1 - t) * (t - q1*qd2)",
        "q1*qd1 + q1*qd1 - q1*q2*qd1 + qd1*qd2 - qd2*q1*t",
        "((((q1))))",
        "0",
        "qd2",
    ];
    for (i, text) in cases.iter().enumerate() {
        agrees([text, cases[(i + 1) % cases.len()]]);
    }
}

#[test]
fn a_large_program_uses_the_thread_buffer_and_agrees() {
    let text: String = (0..200)
        .map(|k| format!("q1*{}.5", k))
        .collect::<Vec<_>>()
        .join(" + ");
    agrees([&text, "qd1"]);
    let input = ExprTorque::<2>::parse(&[text.as_str(), "qd1"]).unwrap();
    assert!(input.tape.len() >= 200);
    assert!(!input.tape.is_small());
}

#[test]
fn programs_of_every_register_file_size_agree() {
    // k distinct constants need k registers and more: every size class, small to large.
    let mut sizes = Vec::new();
    for k in 1..40 {
        let text: String = (0..k)
            .map(|c| format!("q{}*{}.25", 1 + c % 2, c + 1))
            .collect::<Vec<_>>()
            .join(" - ");
        agrees([&text, "sin(qd1) ^ qd2"]);
        let input = ExprTorque::<2>::parse(&[text.as_str(), "0"]).unwrap();
        sizes.push(input.tape.is_small());
    }
    assert!(sizes.first() == Some(&true) && sizes.last() == Some(&false));
}

#[test]
fn joints_share_their_subexpressions() {
    let input = ExprTorque::<2>::parse(&["2*sin(t) - 0.5*qd1", "2*sin(t) - 0.5*qd2"]).unwrap();
    // sin(t) and 2*sin(t) once; per joint the difference with 0.5*qd_i fused into one.
    assert_eq!(input.tape.len(), 4);
    assert!(input.tape.is_small());
    assert!(input.by_tree.is_empty());
    // Constants are folded.
    let input = ExprTorque::<2>::parse(&["-1/4 + 2^10 * sin(pi/2)", "q1"]).unwrap();
    assert_eq!(input.tape.len(), 0);
}

#[test]
fn what_the_program_cannot_express_stays_with_evalexpr() {
    for texts in [
        ["if(t > 1, \"x\", 0)", "q1"],
        ["1; 2", "0"],
        ["len(\"ab\")", "0"],
        ["if(t > 1, 1, true == true)", "0"],
        ["q1 + typeof(1) == \"float\"", "0"],
    ] {
        match ExprTorque::<2>::parse(&texts) {
            Ok(input) => assert_eq!(input.by_tree, vec![0], "{texts:?}"),
            Err(e) => assert!(matches!(e, InputError::Invalid { joint: 1, .. }), "{e}"),
        }
    }
}

/// Well-typed texts over everything the program compiles: numbers, operators, functions,
/// comparisons, logic and `if`.
fn well_typed_text() -> impl Strategy<Value = String> {
    let leaf = prop::sample::select(vec![
        "t", "q1", "q2", "qd1", "qd2", "g1", "g2", "pi", "e", "0", "1", "2", "0.5", "3.25",
        "1e308", "1e-310",
    ])
    .prop_map(String::from);
    leaf.prop_recursive(5, 48, 3, |inner| {
        let s = |v: Vec<&'static str>| prop::sample::select(v);
        let compare = (
            inner.clone(),
            s(vec!["<", ">", "<=", ">=", "==", "!="]),
            inner.clone(),
        )
            .prop_map(|(a, o, b)| format!("({a} {o} {b})"));
        let condition = prop_oneof![
            compare.clone(),
            (compare.clone(), s(vec!["&&", "||"]), compare.clone())
                .prop_map(|(a, o, b)| format!("({a} {o} {b})")),
            compare.clone().prop_map(|c| format!("!{c}")),
            (compare, s(vec!["true", "false"])).prop_map(|(c, b)| format!("({c} == {b})")),
        ];
        let words = |text: &'static str| s(text.split(' ').collect());
        let unary = words(
            "sin cos tan asin acos atan sinh cosh tanh exp ln log log2 log10 sqrt cbrt abs sign \
             floor ceil round math::sin math::exp2 math::asinh math::acosh math::atanh math::abs",
        );
        let binary = words("atan2 pow hypot math::atan2 math::pow math::hypot math::log");
        prop_oneof![
            (
                inner.clone(),
                s(vec!["+", "-", "*", "/", "%", "^"]),
                inner.clone()
            )
                .prop_map(|(a, o, b)| format!("({a} {o} {b})")),
            inner.clone().prop_map(|a| format!("-{a}")),
            (unary, inner.clone()).prop_map(|(f, a)| format!("{f}({a})")),
            (binary, inner.clone(), inner.clone()).prop_map(|(f, a, b)| format!("{f}({a}, {b})")),
            (
                s(vec!["min", "max"]),
                prop::collection::vec(inner.clone(), 1..4)
            )
                .prop_map(|(f, v)| format!("{f}({})", v.join(", "))),
            (condition, inner.clone(), inner).prop_map(|(c, a, b)| format!("if({c}, {a}, {b})")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Every well-typed text is compiled, and gives the tree's values bit for bit.
    #[test]
    fn well_typed_texts_compile_and_agree(a in well_typed_text(), b in well_typed_text()) {
        let input = ExprTorque::<2>::parse(&[a.as_str(), b.as_str()]);
        prop_assert!(input.is_ok(), "{:?}", input.err());
        let input = input.unwrap();
        prop_assert!(input.by_tree.is_empty(), "`{}` / `{}` not compiled", a, b);
        for (t, q, qd, g) in states() {
            let tau = input.tape.eval(t, &q, &qd, &g);
            for (i, text) in [&a, &b].into_iter().enumerate() {
                let want = by_tree(&input, i, (t, &q, &qd, &g));
                prop_assert!(want.is_ok(), "`{}`: the tree fails: {:?}", text, want);
                let want = want.unwrap();
                prop_assert!(same(tau[i], want), "`{}`: tape {} tree {}", text, tau[i], want);
            }
        }
    }

    /// Random token soups: whatever parses and compiles gives the tree's values, and a
    /// compiled text never fails in the tree either.
    #[test]
    fn random_texts_agree_with_the_tree(
        parts in prop::collection::vec(
            prop::sample::select(vec![
                "t", "q1", "qd2", "g1", "pi", "e", "sin(", "atan2(", "if(", "min(", "max(",
                "math::log(", "sign(", "(", ")", ",", "+", "-", "*", "/", "%", "^", "!", "==",
                "!=", "<", ">=", "&&", "||", "1", "0.5", "0", "1e308", "true", " ",
            ]),
            1..40,
        )
    ) {
        let text = parts.concat();
        if let Ok(input) = ExprTorque::<2>::parse(&[text.as_str(), "0"]) {
            if input.by_tree.is_empty() {
                for (t, q, qd, g) in states() {
                    let tau = input.tape.eval(t, &q, &qd, &g);
                    let want = by_tree(&input, 0, (t, &q, &qd, &g));
                    prop_assert!(want.is_ok(), "`{}`: the tree fails: {:?}", text, want);
                    let want = want.unwrap();
                    prop_assert!(same(tau[0], want), "`{}`: tape {} tree {}", text, tau[0], want);
                }
            }
        }
    }
}
