//! Reading expressions over the state back in: `2*m2*a1*a2*cos(q2) + b1*qd1 + c1*sign(qd1)`.
//!
//! This is the syntax [`Notation::Code`](super::Notation::Code) prints. It exists so that
//! equations can be typed in by hand (the lecture's, in tests) and compared exactly with
//! derived ones. Names: the model's parameters and constant angles, `q1`.. (a revolute
//! joint's angle only inside `cos`/`sin`; a prismatic joint's position anywhere), `qd1`..,
//! `sign(qd1)`, `pi` inside angles. Division only by numbers, `^` only by integers.

use super::{Angle, Expr, Freq, JointVar, Names, Var};
use crate::rational::Rat;

/// Why a text is not an expression over the state (see the module documentation).
///
/// A token is shown as the parser holds it: `` `Op('*')` ``, `` `Ident("x")` ``.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    /// A character that starts no token.
    #[error("unexpected character `{character}` at offset {offset}")]
    UnexpectedCharacter {
        /// The character.
        character: char,
        /// Its byte offset.
        offset: usize,
    },
    /// A joint angle or `pi` outside `cos()` and `sin()`.
    #[error("an angle (q of a revolute joint, or pi) may only appear inside cos() or sin()")]
    AngleOutsideTrig,
    /// A non-angle where an angle is needed (inside `cos()`, `sin()`, or added to one).
    #[error("`{0:?}` is not an angle: use joint angles, constant angles and pi")]
    NotAnAngle(Expr),
    /// A division by something other than a nonzero number.
    #[error("division only by a nonzero number")]
    DivisionByNonNumber,
    /// An angle times something other than a number.
    #[error("an angle may only be multiplied by a number")]
    AngleTimesNonNumber,
    /// An angle times an angle.
    #[error("product of two angles")]
    ProductOfAngles,
    /// Parentheses and calls nested deeper than the parser goes.
    #[error("expression nested more than {} levels deep", MAX_DEPTH)]
    NestedTooDeep,
    /// An exponent that does not fit a `u32`.
    #[error("exponent `{0}` is not a small integer")]
    ExponentNotSmall(String),
    /// A `^` not followed by an integer.
    #[error("`^` takes an integer exponent")]
    ExponentNotInteger,
    /// A negative exponent.
    #[error("negative exponents are not supported")]
    NegativeExponent,
    /// A number that is not a decimal literal.
    #[error("bad number `{0}`")]
    BadNumber(String),
    /// A `(` without its `)`.
    #[error("missing `)`")]
    MissingCloseParen,
    /// A name that is no parameter, constant angle or joint variable.
    #[error("unknown name `{0}`")]
    UnknownName(String),
    /// A token where an operand should come (as the parser shows tokens).
    #[error("unexpected `{0}`")]
    UnexpectedToken(String),
    /// The text ends where an operand should come.
    #[error("unexpected end of expression")]
    UnexpectedEnd,
    /// An angle combination with a non-integer coefficient.
    #[error("angle coefficients must be integers")]
    NonIntegerAngleCoefficient,
    /// A constant phase that is not a multiple of pi/2.
    #[error("only multiples of pi/2 are exact")]
    InexactPhase,
    /// `sign()` of zero.
    #[error("sign() of zero")]
    SignOfZero,
    /// `sign()` of anything but a joint velocity.
    #[error("sign() takes a joint velocity: sign(qd1)")]
    SignNotOfVelocity,
    /// A call of a function that does not exist.
    #[error("unknown function `{0}`")]
    UnknownFunction(String),
    /// A token after a complete expression (as the parser shows tokens).
    #[error("unexpected `{0}` after the expression")]
    TrailingToken(String),
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Num(String),
    Ident(String),
    Op(char),
}

fn lex(s: &str) -> Result<Vec<Token>, ParseError> {
    let b = s.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i] as char;
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let st = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
                let save = i;
                i += 1;
                if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
                    i += 1;
                }
                if i < b.len() && b[i].is_ascii_digit() {
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                } else {
                    i = save;
                }
            }
            out.push(Token::Num(s[st..i].to_string()));
        } else if c.is_ascii_alphabetic() || c == '_' {
            let st = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push(Token::Ident(s[st..i].to_string()));
        } else if "+-*/^(),".contains(c) {
            out.push(Token::Op(c));
            i += 1;
        } else {
            return Err(ParseError::UnexpectedCharacter {
                character: c,
                offset: i,
            });
        }
    }
    Ok(out)
}

/// A parsed value: an expression, or a linear angle (combination plus multiple of pi).
#[derive(Clone, Debug)]
enum Value {
    /// A canonical expression.
    Expr(Expr),
    /// An angle: a combination of angles (rational coefficients) and the coefficient of pi.
    Angle(Vec<(Angle, Rat)>, Rat),
}

/// The parser's state: the tokens, the position in them and the nesting depth.
struct Parser<'a> {
    tokens: Vec<Token>,
    pos: usize,
    depth: usize,
    names: &'a dyn Names,
}

/// Deepest nesting of parentheses and calls accepted.
const MAX_DEPTH: usize = 200;

fn joint_index(name: &str, prefix: &str, n: usize) -> Option<usize> {
    let rest = name.strip_prefix(prefix)?;
    let i: usize = rest.parse().ok()?;
    (rest.chars().all(|c| c.is_ascii_digit()) && i >= 1 && i <= n).then(|| i - 1)
}

fn to_expr(v: Value) -> Result<Expr, ParseError> {
    match v {
        Value::Expr(e) => Ok(e),
        Value::Angle(k, pi) if k.is_empty() && pi.is_zero() => Ok(Expr::zero()),
        Value::Angle(..) => Err(ParseError::AngleOutsideTrig),
    }
}

fn to_angle(v: Value) -> Result<(Vec<(Angle, Rat)>, Rat), ParseError> {
    match v {
        Value::Angle(k, pi) => Ok((k, pi)),
        Value::Expr(e) => match e.as_constant() {
            Some(c) if c.is_zero() => Ok((vec![], Rat::ZERO)),
            _ => Err(ParseError::NotAnAngle(e)),
        },
    }
}

fn add_angles(a: &[(Angle, Rat)], b: &[(Angle, Rat)], s: &Rat) -> Vec<(Angle, Rat)> {
    let mut out = a.to_vec();
    for (ang, c) in b {
        let c = c * s;
        match out.iter_mut().find(|e| e.0 == *ang) {
            Some(e) => e.1 = &e.1 + &c,
            None => out.push((*ang, c)),
        }
    }
    out.retain(|e| !e.1.is_zero());
    out
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Token::Op(c)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn sum(&mut self) -> Result<Value, ParseError> {
        let mut acc = self.product()?;
        loop {
            let s = if self.eat('+') {
                Rat::ONE
            } else if self.eat('-') {
                Rat::int(-1)
            } else {
                return Ok(acc);
            };
            let rhs = self.product()?;
            acc = match (acc, rhs) {
                (Value::Expr(mut l), Value::Expr(r)) => {
                    l.add_scaled(&r, &s);
                    Value::Expr(l)
                }
                (l, r) => {
                    let ((k1, p1), (k2, p2)) = (to_angle(l)?, to_angle(r)?);
                    Value::Angle(add_angles(&k1, &k2, &s), &p1 + &(&p2 * &s))
                }
            };
        }
    }

    fn product(&mut self) -> Result<Value, ParseError> {
        let mut acc = self.unary()?;
        loop {
            if self.eat('*') {
                let r = self.unary()?;
                acc = self.mul(acc, r)?;
            } else if self.eat('/') {
                let r = to_expr(self.unary()?)?;
                let c = r
                    .as_constant()
                    .filter(|c| !c.is_zero())
                    .ok_or(ParseError::DivisionByNonNumber)?;
                acc = self.mul(
                    acc,
                    Value::Expr(Expr::constant(c.recip().expect("nonzero"))),
                )?;
            } else {
                return Ok(acc);
            }
        }
    }

    fn mul(&self, a: Value, b: Value) -> Result<Value, ParseError> {
        match (a, b) {
            (Value::Angle(k, p), Value::Expr(e)) | (Value::Expr(e), Value::Angle(k, p)) => {
                let c = e.as_constant().ok_or(ParseError::AngleTimesNonNumber)?;
                Ok(Value::Angle(
                    k.into_iter().map(|(a, x)| (a, &x * &c)).collect(),
                    &p * &c,
                ))
            }
            (Value::Angle(..), Value::Angle(..)) => Err(ParseError::ProductOfAngles),
            (Value::Expr(a), Value::Expr(b)) => Ok(Value::Expr(a.mul(&b))),
        }
    }

    fn unary(&mut self) -> Result<Value, ParseError> {
        // A run of signs is counted, not recursed into: `- - - x` is one negation.
        let mut negative = false;
        loop {
            if self.eat('-') {
                negative = !negative;
            } else if !self.eat('+') {
                break;
            }
        }
        let v = self.power()?;
        if negative {
            self.mul(Value::Expr(Expr::int(-1)), v)
        } else {
            Ok(v)
        }
    }

    /// Parentheses and calls nest through here; the depth limit keeps absurd input from
    /// overflowing the stack.
    fn nested(&mut self) -> Result<Value, ParseError> {
        if self.depth >= MAX_DEPTH {
            return Err(ParseError::NestedTooDeep);
        }
        self.depth += 1;
        let v = self.sum();
        self.depth -= 1;
        v
    }

    fn power(&mut self) -> Result<Value, ParseError> {
        let base = self.atom()?;
        if self.eat('^') {
            let neg = self.eat('-');
            let e = match self.peek().cloned() {
                Some(Token::Num(n)) => {
                    self.pos += 1;
                    n.parse::<u32>()
                        .map_err(|_| ParseError::ExponentNotSmall(n.clone()))?
                }
                _ => return Err(ParseError::ExponentNotInteger),
            };
            if neg {
                return Err(ParseError::NegativeExponent);
            }
            return Ok(Value::Expr(to_expr(base)?.pow(e)));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Value, ParseError> {
        let n = self.names.dof();
        match self.peek().cloned() {
            Some(Token::Num(s)) => {
                self.pos += 1;
                Ok(Value::Expr(Expr::constant(
                    Rat::parse_decimal(&s).ok_or_else(|| ParseError::BadNumber(s.clone()))?,
                )))
            }
            Some(Token::Op('(')) => {
                self.pos += 1;
                let v = self.nested()?;
                if !self.eat(')') {
                    return Err(ParseError::MissingCloseParen);
                }
                Ok(v)
            }
            Some(Token::Ident(id)) => {
                self.pos += 1;
                if self.eat('(') {
                    let arg = self.nested()?;
                    if !self.eat(')') {
                        return Err(ParseError::MissingCloseParen);
                    }
                    return self.call(&id, arg);
                }
                if id == "pi" {
                    return Ok(Value::Angle(vec![], Rat::ONE));
                }
                if let Some(i) = joint_index(&id, "qd", n) {
                    return Ok(Value::Expr(Expr::var(Var::Qd(i as u16))));
                }
                if let Some(i) = joint_index(&id, "q", n) {
                    return Ok(match self.names.joint_var(i) {
                        JointVar::Angle(a) => Value::Angle(vec![(a, Rat::ONE)], Rat::ZERO),
                        JointVar::Var(v) => Value::Expr(Expr::var(v)),
                    });
                }
                if let Some(id) = self.names.find_symbol(&id) {
                    return Ok(Value::Expr(Expr::var(Var::Param(id))));
                }
                if let Some(a) = self.names.find_const_angle(&id) {
                    return Ok(Value::Angle(vec![(Angle::Const(a), Rat::ONE)], Rat::ZERO));
                }
                Err(ParseError::UnknownName(id))
            }
            Some(t) => Err(ParseError::UnexpectedToken(format!("{t:?}"))),
            None => Err(ParseError::UnexpectedEnd),
        }
    }

    fn call(&self, f: &str, arg: Value) -> Result<Value, ParseError> {
        match f {
            "cos" | "sin" => {
                let (k, pi) = to_angle(arg)?;
                let mut freq: Freq = Vec::new();
                for (a, c) in k {
                    let c = c.to_i64().ok_or(ParseError::NonIntegerAngleCoefficient)?;
                    freq.push((a, c as i32));
                }
                let quarters = (&pi * &Rat::int(2))
                    .to_i64()
                    .ok_or(ParseError::InexactPhase)?;
                let q = quarters.rem_euclid(4) as i32;
                Ok(Value::Expr(if f == "cos" {
                    Expr::cos(freq, q)
                } else {
                    Expr::sin(freq, q)
                }))
            }
            "sign" => {
                let e = to_expr(arg)?;
                let (k, _) = e.terms().next().ok_or(ParseError::SignOfZero)?;
                match (e.term_count(), k.monomial.as_slice()) {
                    (1, [(Var::Qd(i), 1)]) if k.angles.is_empty() => {
                        Ok(Value::Expr(Expr::var(Var::Sgn(*i))))
                    }
                    _ => Err(ParseError::SignNotOfVelocity),
                }
            }
            _ => Err(ParseError::UnknownFunction(f.to_owned())),
        }
    }
}

impl Expr {
    /// Parses an expression over a model's parameters and state (see the module docs), with
    /// the names of `names` (a [`crate::Symbols`], say).
    pub fn parse(text: &str, names: &dyn Names) -> Result<Expr, ParseError> {
        let mut p = Parser {
            tokens: lex(text)?,
            pos: 0,
            depth: 0,
            names,
        };
        let v = p.sum()?;
        if p.pos != p.tokens.len() {
            return Err(ParseError::TrailingToken(format!("{:?}", p.tokens[p.pos])));
        }
        to_expr(v)
    }
}
