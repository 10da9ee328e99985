//! Torque inputs: closures, constants, zero and text expressions.

use std::f64::consts::{E, PI};

use robot_runtime::input::{ConstantTorque, ExprTorque, InputError, TorqueInput, ZeroTorque};
use robot_runtime::nalgebra::{SVector, Vector1, Vector2, Vector3};

fn eval1(text: &str, t: f64) -> f64 {
    let input = ExprTorque::<1>::parse(&[text]).unwrap_or_else(|e| panic!("{text}: {e}"));
    input
        .torque(t, &Vector1::new(0.25), &Vector1::new(-2.0))
        .unwrap()[0]
}

#[test]
fn expressions_read_as_the_user_types_them() {
    assert_eq!(eval1("1/2", 0.0), 0.5);
    assert_eq!(eval1("3", 0.0), 3.0);
    assert_eq!(eval1("7/2*2", 0.0), 7.0);
    assert_eq!(eval1("2^3", 0.0), 8.0);
    assert_eq!(eval1("7 % 4", 0.0), 3.0);
    assert_eq!(eval1("-1/4", 0.0), -0.25);
    assert_eq!(eval1("pi", 0.0), PI);
    assert_eq!(eval1("e", 0.0), E);
    assert_eq!(eval1("0.5*sin(t)", 1.0), 0.5 * 1.0_f64.sin());
    assert_eq!(eval1("cos(t) + tan(t)", 0.3), 0.3_f64.cos() + 0.3_f64.tan());
    assert_eq!(eval1("exp(t) * sqrt(4)", 1.0), 1.0_f64.exp() * 2.0);
    assert_eq!(eval1("abs(qd1)", 0.0), 2.0);
    assert_eq!(eval1("q1 + 2*qd1", 0.0), 0.25 - 4.0);
    assert_eq!(eval1("sign(0) + sign(-3)", 0.0), -1.0);
    assert_eq!(eval1("min(3, 1, 2) + max(1, 5)", 0.0), 6.0);
    assert_eq!(eval1("atan2(1, 1)", 0.0), PI / 4.0);
    assert_eq!(eval1("log(e) + ln(1) + log10(100)", 0.0), 3.0);
    assert_eq!(eval1("pow(2, 10)", 0.0), 1024.0);
    assert_eq!(eval1("if(t > 1, 1, 0)", 2.0), 1.0);
    assert_eq!(eval1("math::sin(t)", 2.0), 2.0_f64.sin());
    assert_eq!(eval1("1e-3 * t", 2.0), 2e-3);
}

#[test]
fn expressions_see_every_joint() {
    let input = ExprTorque::<3>::parse(&["q1 + qd3", "q2 * t", "qd1 - q3"]).unwrap();
    let q = Vector3::new(1.0, 2.0, 3.0);
    let qd = Vector3::new(10.0, 20.0, 30.0);
    assert_eq!(input.torque(0.5, &q, &qd), Ok(Vector3::new(31.0, 1.0, 7.0)));
    assert_eq!(input.expressions(), vec!["q1 + qd3", "q2 * t", "qd1 - q3"]);
    // Joints of another arm size are unknown variables.
    assert!(ExprTorque::<2>::parse(&["q3", "0"]).is_err());
    // Input is shareable across sweep threads.
    fn is_sync<T: Send + Sync>(_: &T) {}
    is_sync(&input);
}

#[test]
fn closures_constants_and_zero() {
    let q = Vector2::new(0.1, 0.2);
    let qd = Vector2::new(-1.0, 1.0);
    let closure = |t: f64, q: &SVector<f64, 2>, qd: &SVector<f64, 2>| q * t + qd;
    assert_eq!(closure.torque(2.0, &q, &qd), Ok(Vector2::new(-0.8, 1.4)));
    assert_eq!(
        ConstantTorque(Vector2::new(0.1, 0.0)).torque(5.0, &q, &qd),
        Ok(Vector2::new(0.1, 0.0))
    );
    assert_eq!(
        Vector2::new(1.0, 2.0).torque(5.0, &q, &qd),
        Ok(Vector2::new(1.0, 2.0))
    );
    assert_eq!(
        TorqueInput::<2>::torque(&ZeroTorque, 1.0, &q, &qd),
        Ok(Vector2::zeros())
    );
}

#[test]
fn a_failing_expression_gives_an_error_not_a_number() {
    let input = ExprTorque::<1>::parse(&["if(t > 1, \"x\", 0)"]).unwrap();
    let z = Vector1::zeros();
    assert_eq!(input.torque(0.5, &z, &z), Ok(Vector1::zeros()));
    // The one method of an input gives the error, never a NaN torque.
    match input.torque(2.0, &z, &z) {
        Err(InputError::Evaluation {
            joint: 1,
            t,
            message,
            ..
        }) => {
            assert_eq!(t, 2.0);
            assert!(message.contains("is not a number"), "{message}");
        }
        other => panic!("expected an evaluation error, got {other:?}"),
    }
}
