//! Numbers as the URDF wrote them (text kept, so that nothing is rounded where no arithmetic
//! happens), angles snapped at quarter turns, and frames (`<origin xyz rpy>`) composed with
//! the texts kept wherever the composition needs no arithmetic.

use super::rigid::{self, Iso, Mat3};
use crate::model::PExpr;
use crate::model::decimal;
use crate::model::exact::MAX_EXACT_DIGITS;
use crate::model::frame::{quarter_turn_expr, quarter_turns};

/// A number: its value, and its text when it is the URDF's own decimal (with a leading `-`
/// when negative, in the grammar of [`PExpr::Num`]); `None` for a computed value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Num {
    pub value: f64,
    pub text: Option<String>,
}

impl Num {
    /// The literal 0.
    pub(crate) fn zero() -> Num {
        Num::literal(0.0, "0")
    }

    /// A literal with its text.
    pub(crate) fn literal(value: f64, text: &str) -> Num {
        Num {
            value,
            text: Some(text.to_owned()),
        }
    }

    /// A computed value (no text; -0 is 0), rounded to [`decimal::MODEL_DIGITS`]
    /// significant digits: the value is what its text ([`Num::expr`]) reads back, so that a
    /// model written out and read again is the same model (see [`decimal`]).
    pub(crate) fn computed(value: f64) -> Num {
        Num {
            value: decimal::round(value, decimal::MODEL_DIGITS),
            text: None,
        }
    }

    /// One number of an attribute; `Err` says why it is not a finite number.
    pub(crate) fn parse(token: &str) -> Result<Num, String> {
        let value: f64 = token
            .parse()
            .map_err(|_| format!("`{}` is not a number", short(token)))?;
        if !value.is_finite() {
            return Err(format!("`{}` is not a finite number", short(token)));
        }
        let unsigned = token.strip_prefix('+').unwrap_or(token);
        let digits = unsigned.strip_prefix('-').unwrap_or(unsigned);
        let text = if !is_decimal(digits) {
            None
        } else if digits
            .bytes()
            .take_while(|b| *b != b'e' && *b != b'E')
            .filter(u8::is_ascii_digit)
            .count() as u64
            > MAX_EXACT_DIGITS
        {
            // Kept exact, it would make every derivation with it crawl.
            return Err(format!(
                "`{}` has over {MAX_EXACT_DIGITS} digits: write it with fewer",
                short(token)
            ));
        } else if value == 0.0 {
            Some(digits.to_owned())
        } else {
            Some(unsigned.to_owned())
        };
        Ok(Num {
            value: if value == 0.0 { 0.0 } else { value },
            text,
        })
    }

    /// As an expression: the text verbatim (`Neg(Num)` when negative), else the shortest
    /// text of the value (computed values are rounded, so at most 15 digits).
    pub(crate) fn expr(&self) -> PExpr {
        match &self.text {
            Some(t) => match t.strip_prefix('-') {
                Some(d) => PExpr::Neg(Box::new(PExpr::Num(d.to_owned()))),
                None => PExpr::Num(t.clone()),
            },
            None => value_expr(self.value),
        }
    }
}

/// The shortest round-trip text of a value as an expression (`Neg(Num)` when negative),
/// with an exponent when very small or large (`2.5e-35`).
pub(crate) fn value_expr(value: f64) -> PExpr {
    let num = PExpr::Num(decimal::text(value.abs(), decimal::EXACT_DIGITS));
    if value < 0.0 {
        PExpr::Neg(Box::new(num))
    } else {
        num
    }
}

/// The start of a long token for messages.
pub(crate) fn short(token: &str) -> String {
    if token.chars().count() <= 40 {
        token.to_owned()
    } else {
        format!("{}...", token.chars().take(30).collect::<String>())
    }
}

/// Whether `s` is `digit+ ('.' digit+)? ([eE] [+-]? digit+)?`, the grammar of `PExpr::Num`.
fn is_decimal(s: &str) -> bool {
    let b = s.as_bytes();
    let mut i = 0;
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > start
    };
    if !digits(&mut i) {
        return false;
    }
    if i < b.len() && b[i] == b'.' {
        i += 1;
        if !digits(&mut i) {
            return false;
        }
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        if !digits(&mut i) {
            return false;
        }
    }
    i == b.len()
}

/// An rpy angle: the number, and the multiple of pi/2 it was snapped to, if any.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Angle {
    pub num: Num,
    pub quarter: Option<i64>,
}

impl Angle {
    /// The angle 0.
    pub(crate) fn zero() -> Angle {
        Angle {
            num: Num::zero(),
            quarter: None,
        }
    }

    /// The number, snapped when it is a nonzero multiple of pi/2 to double precision.
    pub(crate) fn new(num: Num) -> Angle {
        let quarter = quarter_turns(&num.expr()).map(|(k, _)| k);
        Angle { num, quarter }
    }

    /// A computed angle, snapped like [`Angle::new`] before its value is rounded (a
    /// composition of quarter turns comes out as the double nearest to a multiple of pi/2,
    /// which rounding to 15 digits would move off it).
    pub(crate) fn computed(value: f64) -> Angle {
        match quarter_turns(&Num { value, text: None }.expr()) {
            Some((k, _)) => Angle {
                num: Num::computed(value),
                quarter: Some(k),
            },
            None => Angle::new(Num::computed(value)),
        }
    }

    /// Whether the angle is (snapped to) zero.
    pub(crate) fn is_zero(&self) -> bool {
        self.quarter == Some(0) || (self.quarter.is_none() && self.num.value == 0.0)
    }

    /// Cosine and sine, exact at quarter turns.
    pub(crate) fn cos_sin(&self) -> (f64, f64) {
        rigid::cos_sin(self.num.value, self.quarter)
    }

    /// As an expression: `k pi/2` when snapped, else the number.
    pub(crate) fn expr(&self) -> PExpr {
        match self.quarter {
            Some(k) => quarter_turn_expr(k),
            None => self.num.expr(),
        }
    }
}

/// A frame in an outer frame, as `<origin xyz rpy>` gives it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Pose {
    pub xyz: [Num; 3],
    pub rpy: [Angle; 3],
}

impl Pose {
    /// The identity.
    pub(crate) fn identity() -> Pose {
        Pose {
            xyz: [Num::zero(), Num::zero(), Num::zero()],
            rpy: [Angle::zero(), Angle::zero(), Angle::zero()],
        }
    }

    /// The rotation matrix `Rz(yaw) Ry(pitch) Rx(roll)`.
    pub(crate) fn rot(&self) -> Mat3 {
        rigid::rpy_matrix([0, 1, 2].map(|k| self.rpy[k].cos_sin()))
    }

    /// As a numeric transform.
    pub(crate) fn iso(&self) -> Iso {
        Iso {
            rot: self.rot(),
            pos: [0, 1, 2].map(|k| self.xyz[k].value),
        }
    }

    fn rot_is_identity(&self) -> bool {
        self.rpy.iter().all(Angle::is_zero)
    }

    fn pos_is_zero(&self) -> bool {
        self.xyz.iter().all(|n| n.value == 0.0)
    }

    /// `self * inner`: the frame `inner` (given in this frame) in the outer frame. Parts
    /// that need no arithmetic (a rotation composed with the identity, an offset plus 0)
    /// keep their texts; the rest is computed.
    pub(crate) fn then(&self, inner: &Pose) -> Pose {
        let rpy = if self.rot_is_identity() {
            inner.rpy.clone()
        } else if inner.rot_is_identity() {
            self.rpy.clone()
        } else {
            rigid::matrix_rpy(&rigid::mul(&self.rot(), &inner.rot())).map(Angle::computed)
        };
        let xyz = if inner.pos_is_zero() {
            self.xyz.clone()
        } else if self.rot_is_identity() {
            [0, 1, 2].map(|k| {
                let (a, b) = (&self.xyz[k], &inner.xyz[k]);
                if a.value == 0.0 {
                    b.clone()
                } else if b.value == 0.0 {
                    a.clone()
                } else {
                    Num::computed(a.value + b.value)
                }
            })
        } else {
            let p = self.iso().then(&inner.iso()).pos;
            p.map(Num::computed)
        };
        Pose { xyz, rpy }
    }
}

/// `a`, `b`, `c` (at most 30, then how many more).
pub(crate) fn name_list<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let names: Vec<&str> = names.collect();
    let mut out: Vec<String> = names.iter().take(30).map(|n| format!("`{n}`")).collect();
    if names.len() > 30 {
        out.push(format!("and {} more", names.len() - 30));
    }
    out.join(", ")
}

/// The whitespace-separated tokens of an attribute value with their byte offsets.
pub(crate) fn tokens(value: &str) -> impl Iterator<Item = (usize, &str)> {
    value
        .split(|c: char| c.is_ascii_whitespace())
        .scan(0usize, |offset, token| {
            let at = *offset;
            *offset += token.len() + 1;
            Some((at, token))
        })
        .filter(|(_, t)| !t.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texts_kept_when_decimal() {
        assert_eq!(Num::parse("0.5").unwrap().text.as_deref(), Some("0.5"));
        assert_eq!(Num::parse("-0.5").unwrap().text.as_deref(), Some("-0.5"));
        assert_eq!(Num::parse("+2E-3").unwrap().text.as_deref(), Some("2E-3"));
        assert_eq!(Num::parse("-0.0").unwrap().text.as_deref(), Some("0.0"));
        assert_eq!(Num::parse(".5").unwrap().text, None);
        assert_eq!(Num::parse("1.").unwrap().text, None);
        assert!(Num::parse("inf").is_err());
        assert!(Num::parse("NaN").is_err());
        assert!(Num::parse("1e999").is_err());
        assert!(Num::parse("0x10").is_err());
        let long = format!("0.{}", "3".repeat(1000));
        assert!(Num::parse(&long).unwrap_err().contains("over 1000 digits"));
        assert!(Num::parse(&long[..1000]).is_ok());
        assert_eq!(
            Num::parse("-0.25").unwrap().expr(),
            PExpr::Neg(Box::new(PExpr::Num("0.25".into())))
        );
        assert_eq!(Num::parse(".5").unwrap().expr(), PExpr::Num("0.5".into()));
    }

    #[test]
    fn composition_keeps_texts_where_no_arithmetic() {
        let a = Pose {
            xyz: [Num::zero(), Num::zero(), Num::parse("0.107").unwrap()],
            rpy: [Angle::zero(), Angle::zero(), Angle::zero()],
        };
        let b = Pose {
            xyz: [Num::zero(), Num::zero(), Num::zero()],
            rpy: [
                Angle::zero(),
                Angle::zero(),
                Angle::new(Num::parse("-0.7853981633974483").unwrap()),
            ],
        };
        let c = a.then(&b);
        assert_eq!(c.xyz[2].text.as_deref(), Some("0.107"));
        assert_eq!(c.rpy[2].num.text.as_deref(), Some("-0.7853981633974483"));
        // Two quarter turns about z: a half turn, snapped.
        let q = Pose {
            xyz: [Num::parse("1").unwrap(), Num::zero(), Num::zero()],
            rpy: [
                Angle::zero(),
                Angle::zero(),
                Angle::new(Num::parse("1.5707963267948966").unwrap()),
            ],
        };
        let h = q.then(&q);
        assert_eq!(h.xyz[0].value, 1.0);
        assert_eq!(h.xyz[1].value, 1.0);
        let r = h.rot();
        assert_eq!(r[0][0], -1.0);
        assert!(h.rpy.iter().all(|a| a.is_zero() || a.quarter.is_some()));
    }
}
