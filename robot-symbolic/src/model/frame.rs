//! Angles of general frames: an rpy angle written as a decimal that is a multiple of pi/2
//! to within 1e-9 (URDF files write `1.5707963267948966` or `3.14159265359`) is snapped to
//! the exact multiple, so that the frame is a signed permutation and the equations stay
//! exact.

use super::pexpr::PExpr;

/// How close to a multiple of pi/2 an rpy angle must be to snap.
pub const SNAP_TOLERANCE: f64 = 1e-9;

/// The multiple `k` of pi/2 that a plain number (`Num` or `Neg(Num)`) is within
/// [`SNAP_TOLERANCE`] of, with the number's value; `None` for anything else, for exact
/// zero (nothing to snap) and for expressions, which are exact as written.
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
    let k = (value / std::f64::consts::FRAC_PI_2).round();
    let off = (value - k * std::f64::consts::FRAC_PI_2).abs();
    (off <= SNAP_TOLERANCE).then_some((k as i64, value))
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
        assert_eq!(quarter_turns(&num(3.14159265359)).map(|x| x.0), Some(2));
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
