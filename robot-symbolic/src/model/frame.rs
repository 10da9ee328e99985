//! Angles of general frames: an rpy angle written as a decimal that *is* a multiple of
//! pi/2 to double precision (URDF files write `1.5707963267948966`, the double nearest to
//! pi/2) is taken as that exact multiple, so that the frame is a signed permutation and
//! the equations stay exact. Any other decimal is kept exactly as written, however close
//! it comes: the UR files' `1.57079632679` is 4.9e-12 short of pi/2, and Pinocchio and
//! MuJoCo read it as that number, so robot-sim does too (a file gets exact structural
//! zeros by writing `pi/2`, or the double nearest to it).

use super::pexpr::PExpr;

/// The multiple `k` of pi/2 that a plain number (`Num` or `Neg(Num)`) equals to double
/// precision, with the number's value: the number parses to the double nearest to
/// `k pi/2`, or to `k` times the double nearest to pi/2 (what a program printing
/// `k * M_PI_2` writes). `None` for anything else, for exact zero (nothing to snap) and for
/// expressions, which are exact as written.
pub fn quarter_turns(e: &PExpr) -> Option<(i64, f64)> {
    let value = match e {
        PExpr::Num(s) => s.parse::<f64>().ok()?,
        PExpr::Neg(inner) => match inner.as_ref() {
            PExpr::Num(s) => -s.parse::<f64>().ok()?,
            _ => return None,
        },
        _ => return None,
    };
    if value == 0.0 || !value.is_finite() || value.abs() > 1e6 {
        return None;
    }
    use std::f64::consts::FRAC_PI_2;
    // pi/2 = FRAC_PI_2 + PI_2_LOW to about 1e-33, so one fused multiply-add rounds k pi/2
    // itself (k * FRAC_PI_2 can be an ulp away from it, e.g. for k = 3).
    const PI_2_LOW: f64 = 6.123_233_995_736_766e-17;
    let k = (value / FRAC_PI_2).round();
    let nearest = k.mul_add(FRAC_PI_2, k * PI_2_LOW);
    (value == nearest || value == k * FRAC_PI_2).then_some((k as i64, value))
}

/// `k pi/2` as an expression: `0`, `pi/2`, `-pi/2`, `pi`, `3*pi/2`, ...
pub fn quarter_turn_expr(k: i64) -> PExpr {
    let half_pi = || PExpr::Div(Box::new(PExpr::Pi), Box::new(PExpr::Num("2".into())));
    let positive = match k.unsigned_abs() {
        0 => return PExpr::zero(),
        1 => half_pi(),
        2 => PExpr::Pi,
        n if n % 2 == 0 => PExpr::Mul(
            Box::new(PExpr::Num((n / 2).to_string())),
            Box::new(PExpr::Pi),
        ),
        n => PExpr::Mul(Box::new(PExpr::Num(n.to_string())), Box::new(half_pi())),
    };
    if k < 0 {
        PExpr::Neg(Box::new(positive))
    } else {
        positive
    }
}

/// The text of `k pi/2` for messages.
pub fn quarter_turn_text(k: i64) -> String {
    quarter_turn_expr(k).to_string()
}

#[cfg(test)]
#[allow(clippy::approx_constant)] // the decimals URDF files write
mod tests {
    use super::*;

    fn num(v: f64) -> PExpr {
        let n = PExpr::Num(format!("{}", v.abs()));
        if v < 0.0 { PExpr::Neg(Box::new(n)) } else { n }
    }

    #[test]
    fn snaps_multiples_of_half_pi_only() {
        assert_eq!(
            quarter_turns(&num(1.5707963267948966)).map(|x| x.0),
            Some(1)
        );
        assert_eq!(
            quarter_turns(&num(-1.5707963267948966)).map(|x| x.0),
            Some(-1)
        );
        assert_eq!(
            quarter_turns(&num(std::f64::consts::PI)).map(|x| x.0),
            Some(2)
        );
        assert_eq!(quarter_turns(&num(4.71238898038469)).map(|x| x.0), Some(3));
        assert_eq!(
            quarter_turns(&num(-4.71238898038469)).map(|x| x.0),
            Some(-3)
        );
        assert_eq!(quarter_turns(&num(6.283185307179586)).map(|x| x.0), Some(4));
        // Written short of pi/2 or pi: kept as written (the UR and Kinova files' values).
        assert_eq!(quarter_turns(&num(3.14159265359)), None);
        assert_eq!(quarter_turns(&num(1.57079632679)), None);
        assert_eq!(quarter_turns(&num(-1.570796327)), None);
        assert_eq!(quarter_turns(&num(1.5707963267948963)), None);
        assert_eq!(quarter_turns(&num(1.5708)), None);
        assert_eq!(quarter_turns(&num(0.0)), None);
        assert_eq!(quarter_turns(&num(0.3)), None);
        assert_eq!(quarter_turns(&PExpr::Pi), None);
    }

    #[test]
    fn expressions_evaluate_to_the_multiple() {
        for k in -5..=5 {
            let v = quarter_turn_expr(k).eval(&|_| None).unwrap();
            assert!(
                (v - k as f64 * std::f64::consts::FRAC_PI_2).abs() < 1e-15,
                "{k}"
            );
        }
        assert_eq!(quarter_turn_text(1), "pi/2");
        assert_eq!(quarter_turn_text(-2), "-pi");
    }
}
