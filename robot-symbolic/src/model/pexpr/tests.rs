use super::*;

fn p(text: &str) -> PExpr {
    match PExpr::parse(text) {
        Ok(e) => e,
        Err(e) => panic!("`{text}` should parse: {e}"),
    }
}
fn num(t: &str) -> Box<PExpr> {
    Box::new(PExpr::Num(t.to_owned()))
}
fn par(t: &str) -> Box<PExpr> {
    Box::new(PExpr::Param(t.to_owned()))
}

#[test]
fn pi_over_two() {
    assert_eq!(p("pi/2"), PExpr::Div(Box::new(PExpr::Pi), num("2")));
}

#[test]
fn unary_minus_binds_looser_than_power() {
    assert_eq!(
        p("-a^2"),
        PExpr::Neg(Box::new(PExpr::Pow(par("a"), num("2"))))
    );
    assert_eq!(
        p("-a*b"),
        PExpr::Mul(Box::new(PExpr::Neg(par("a"))), par("b"))
    );
    assert_eq!(
        p("2^-1"),
        PExpr::Pow(num("2"), Box::new(PExpr::Neg(num("1"))))
    );
}

#[test]
fn power_is_right_associative_and_others_left() {
    assert_eq!(
        p("a^b^c"),
        PExpr::Pow(par("a"), Box::new(PExpr::Pow(par("b"), par("c"))))
    );
    assert_eq!(
        p("a - b - c"),
        PExpr::Sub(Box::new(PExpr::Sub(par("a"), par("b"))), par("c"))
    );
    assert_eq!(
        p("a / b / c"),
        PExpr::Div(Box::new(PExpr::Div(par("a"), par("b"))), par("c"))
    );
    assert_eq!(
        p("a + b*c"),
        PExpr::Add(par("a"), Box::new(PExpr::Mul(par("b"), par("c"))))
    );
}

#[test]
fn literals_are_kept_as_written() {
    for lit in ["1", "0.5", "1e-3", "2.5E+2", "0.4318"] {
        assert_eq!(p(lit), PExpr::Num(lit.to_owned()));
    }
}

#[test]
fn functions_and_pi() {
    assert_eq!(
        p("sqrt(m1*l1)"),
        PExpr::Call(Func::Sqrt, Box::new(PExpr::Mul(par("m1"), par("l1"))))
    );
    let e = p("sin(pi/6) + cos(0) + tan(x)");
    assert_eq!(e.params(), vec!["x".to_owned()]);
}

#[test]
fn printing_is_minimal() {
    for (text, printed) in [
        ("(a + b) * c", "(a + b)*c"),
        ("a + (b + c)", "a + (b + c)"),
        ("(a + b) + c", "a + b + c"),
        ("a - (b - c)", "a - (b - c)"),
        ("-(a^2)", "-a^2"),
        ("(-a)^2", "(-a)^2"),
        ("-(a*b)", "-(a*b)"),
        ("(a^b)^c", "(a^b)^c"),
        ("a^(b^c)", "a^b^c"),
        ("m1*l1^2/12", "m1*l1^2/12"),
        ("a*(b/c)", "a*(b/c)"),
        ("- - a", "-(-a)"),
        ("a + -b", "a + (-b)"),
        ("-l1/2", "-l1/2"),
        ("a + (b*c)", "a + b*c"),
        ("a - (b/c)^2", "a - (b/c)^2"),
    ] {
        assert_eq!(p(text).to_string(), printed, "printing `{text}`");
    }
}

#[test]
fn errors_point_at_the_problem() {
    let cases = [
        ("a +", 3, "unexpected end"),
        ("a + * b", 4, "unexpected `*`"),
        ("(a + b", 0, "unclosed"),
        ("a b", 2, "after a complete expression"),
        ("2a", 1, "right after a number"),
        ("foo(1)", 0, "unknown function"),
        ("sin", 0, "must be called"),
        ("a $ b", 2, "unexpected character"),
        (".5", 0, "start with a digit"),
        ("1e", 2, "exponent"),
        ("", 0, "unexpected end"),
    ];
    for (text, offset, phrase) in cases {
        match PExpr::parse(text) {
            Ok(e) => panic!("`{text}` parsed as {e:?}"),
            Err(err) => {
                assert_eq!(err.offset, offset, "offset for `{text}`: {err}");
                assert!(
                    err.kind.to_string().contains(phrase),
                    "message for `{text}`: {err}"
                );
            }
        }
    }
}

#[test]
fn eval_and_its_errors() {
    let lookup = |n: &str| match n {
        "a" => Some(2.0),
        "z" => Some(0.0),
        _ => None,
    };
    let e = |t: &str| p(t).eval(&lookup);
    assert_eq!(e("a^3 - 1"), Ok(7.0));
    assert_eq!(e("-a^2"), Ok(-4.0));
    assert!((e("sin(pi/2)").unwrap_or(0.0) - 1.0).abs() < 1e-15);
    assert!(e("1/z").is_err_and(|m| m.to_string().contains("division by zero")));
    assert!(e("sqrt(-a)").is_err_and(|m| m.to_string().contains("square root")));
    assert!(e("b").is_err_and(|m| m.to_string().contains("unknown parameter `b`")));
    assert!(e("z^-1").is_err_and(|m| m.to_string().contains("division by zero")));
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let deep = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
    assert!(PExpr::parse(&deep).is_err_and(|e| e.kind.to_string().contains("nested")));
    let fine = format!("{}1{}", "(".repeat(50), ")".repeat(50));
    assert_eq!(PExpr::parse(&fine), Ok(PExpr::Num("1".to_owned())));
}

#[test]
fn zero_literals() {
    assert!(PExpr::zero().is_zero_literal());
    assert!(p("0.0").is_zero_literal());
    assert!(p("-0").is_zero_literal());
    assert!(p("0e3").is_zero_literal());
    assert!(!p("0.01").is_zero_literal());
    assert!(!p("a").is_zero_literal());
}

#[test]
fn params_dedup_in_order() {
    assert_eq!(p("b*a + b/c").params(), vec!["b", "a", "c"]);
}

mod roundtrip {
    use super::super::*;
    use proptest::prelude::*;

    fn leaf() -> impl Strategy<Value = PExpr> {
        prop_oneof![
            prop::sample::select(vec!["0", "1", "2.5", "1e-3", "0.4318", "2.5E+2"])
                .prop_map(|s| PExpr::Num(s.to_owned())),
            Just(PExpr::Pi),
            prop::sample::select(vec!["a", "m1", "l_2"]).prop_map(|s| PExpr::Param(s.to_owned())),
        ]
    }

    fn expr() -> impl Strategy<Value = PExpr> {
        leaf().prop_recursive(5, 40, 2, |inner| {
            let b = |e: PExpr| Box::new(e);
            prop_oneof![
                inner.clone().prop_map(move |a| PExpr::Neg(b(a))),
                (inner.clone(), inner.clone()).prop_map(move |(x, y)| PExpr::Add(b(x), b(y))),
                (inner.clone(), inner.clone()).prop_map(move |(x, y)| PExpr::Sub(b(x), b(y))),
                (inner.clone(), inner.clone()).prop_map(move |(x, y)| PExpr::Mul(b(x), b(y))),
                (inner.clone(), inner.clone()).prop_map(move |(x, y)| PExpr::Div(b(x), b(y))),
                (inner.clone(), inner.clone()).prop_map(move |(x, y)| PExpr::Pow(b(x), b(y))),
                (
                    prop::sample::select(vec![Func::Sin, Func::Cos, Func::Tan, Func::Sqrt]),
                    inner
                )
                    .prop_map(move |(f, x)| PExpr::Call(f, b(x))),
            ]
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]
        #[test]
        fn print_then_parse_is_identity(e in expr()) {
            let printed = e.to_string();
            prop_assert_eq!(PExpr::parse(&printed), Ok(e), "printed as `{}`", printed);
        }
    }
}
