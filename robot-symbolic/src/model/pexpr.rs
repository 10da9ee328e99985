//! Parameter expressions: the small arithmetic language every number of a model file may be
//! written in (`"m1*l1^2/12"`, `"pi/2"`, `"-g"`).
//!
//! Grammar (whitespace between tokens is ignored):
//!
//! ```text
//! expr   := term (('+' | '-') term)*
//! term   := unary (('*' | '/') unary)*
//! unary  := ('-' | '+') unary | power
//! power  := atom ('^' unary)?                 right associative: a^b^c = a^(b^c)
//! atom   := number | 'pi' | name | func '(' expr ')' | '(' expr ')'
//! func   := 'sin' | 'cos' | 'tan' | 'sqrt'
//! number := digit+ ('.' digit+)? (('e' | 'E') ('+' | '-')? digit+)?
//! name   := [A-Za-z_][A-Za-z0-9_]*
//! ```
//!
//! `^` binds tighter than unary minus, as in mathematics: `-a^2` is `-(a^2)`.

use std::fmt;

/// A parameter expression as written in a model file.
#[derive(Clone, Debug, PartialEq)]
pub enum PExpr {
    /// A decimal literal exactly as written (e.g. "0.4318", "2", "1e-3"); kept as text so that
    /// the symbolic core can turn it into an exact rational.
    ///
    /// The text is always unsigned and follows the `number` rule of the module grammar
    /// (`digit+ ('.' digit+)? ([eE] [+-]? digit+)?`); a negative literal is `Neg(Num(..))`.
    Num(String),
    /// The constant pi.
    Pi,
    /// A named model parameter.
    Param(String),
    /// Unary minus.
    Neg(Box<PExpr>),
    /// Sum.
    Add(Box<PExpr>, Box<PExpr>),
    /// Difference.
    Sub(Box<PExpr>, Box<PExpr>),
    /// Product.
    Mul(Box<PExpr>, Box<PExpr>),
    /// Quotient.
    Div(Box<PExpr>, Box<PExpr>),
    /// Power, base first.
    Pow(Box<PExpr>, Box<PExpr>),
    /// A call of a built-in function.
    Call(Func, Box<PExpr>),
}

/// The built-in functions of parameter expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    /// Sine (radians).
    Sin,
    /// Cosine (radians).
    Cos,
    /// Tangent (radians).
    Tan,
    /// Square root.
    Sqrt,
}

impl Func {
    /// The function's name as written in expressions.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Sqrt => "sqrt",
        }
    }

    /// The function of that name, if there is one.
    pub fn from_name(name: &str) -> Option<Func> {
        match name {
            "sin" => Some(Func::Sin),
            "cos" => Some(Func::Cos),
            "tan" => Some(Func::Tan),
            "sqrt" => Some(Func::Sqrt),
            _ => None,
        }
    }
}

/// A syntax error in a parameter expression.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("at offset {offset}: {message}")]
pub struct PExprError {
    /// Byte offset into the expression text where the problem is.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

impl PExpr {
    /// Parses an expression; see the module documentation for the grammar.
    pub fn parse(text: &str) -> Result<PExpr, PExprError> {
        let tokens = lex(text)?;
        let mut parser = Parser {
            tokens: &tokens,
            pos: 0,
            depth: 0,
            end: text.len(),
        };
        let (expr, _) = parser.expr()?;
        match parser.peek() {
            None => Ok(expr),
            Some(tok) => Err(PExprError {
                offset: tok.offset,
                message: format!("unexpected {} after a complete expression", tok.kind),
            }),
        }
    }

    /// The literal `0`.
    pub fn zero() -> PExpr {
        PExpr::Num("0".to_owned())
    }

    /// Whether this is a literal zero (`0`, `0.0`, `0e5`, ... and their negations).
    pub fn is_zero_literal(&self) -> bool {
        match self {
            PExpr::Num(text) => mantissa_is_zero(text),
            PExpr::Neg(inner) => inner.is_zero_literal(),
            _ => false,
        }
    }

    /// Evaluates the expression with `lookup` giving parameter values.
    ///
    /// Errors (as a message naming the problem) on an unknown parameter, a division by zero,
    /// the square root of a negative number, or any other non-finite intermediate result.
    pub fn eval(&self, lookup: &dyn Fn(&str) -> Option<f64>) -> Result<f64, String> {
        let value = match self {
            PExpr::Num(text) => text
                .parse::<f64>()
                .map_err(|_| format!("`{text}` is not a number"))?,
            PExpr::Pi => std::f64::consts::PI,
            PExpr::Param(name) => {
                lookup(name).ok_or_else(|| format!("unknown parameter `{name}`"))?
            }
            PExpr::Neg(a) => -a.eval(lookup)?,
            PExpr::Add(a, b) => a.eval(lookup)? + b.eval(lookup)?,
            PExpr::Sub(a, b) => a.eval(lookup)? - b.eval(lookup)?,
            PExpr::Mul(a, b) => a.eval(lookup)? * b.eval(lookup)?,
            PExpr::Div(a, b) => {
                let num = a.eval(lookup)?;
                let den = b.eval(lookup)?;
                if den == 0.0 {
                    return Err(format!("division by zero (`{b}` is 0)"));
                }
                num / den
            }
            PExpr::Pow(a, b) => {
                let base = a.eval(lookup)?;
                let exp = b.eval(lookup)?;
                if base == 0.0 && exp < 0.0 {
                    return Err(format!("division by zero (`{a}` is 0 in a negative power)"));
                }
                if base < 0.0 && exp.fract() != 0.0 {
                    return Err(format!(
                        "negative base `{a}` raised to the non-integer power `{b}`"
                    ));
                }
                base.powf(exp)
            }
            PExpr::Call(func, a) => {
                let x = a.eval(lookup)?;
                match func {
                    Func::Sin => x.sin(),
                    Func::Cos => x.cos(),
                    Func::Tan => x.tan(),
                    Func::Sqrt => {
                        if x < 0.0 {
                            return Err(format!("square root of a negative number (`{a}` is {x})"));
                        }
                        x.sqrt()
                    }
                }
            }
        };
        if value.is_finite() {
            Ok(value)
        } else {
            Err(format!("`{}` is not finite", excerpt(&self.to_string())))
        }
    }

    /// The parameter names used, each once, in order of first appearance.
    pub fn params(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.collect_params(&mut out);
        out
    }

    fn collect_params(&self, out: &mut Vec<String>) {
        match self {
            PExpr::Num(_) | PExpr::Pi => {}
            PExpr::Param(name) => {
                if !out.iter().any(|n| n == name) {
                    out.push(name.clone());
                }
            }
            PExpr::Neg(a) | PExpr::Call(_, a) => a.collect_params(out),
            PExpr::Add(a, b)
            | PExpr::Sub(a, b)
            | PExpr::Mul(a, b)
            | PExpr::Div(a, b)
            | PExpr::Pow(a, b) => {
                a.collect_params(out);
                b.collect_params(out);
            }
        }
    }

    /// Binding strength when printed; higher binds tighter.
    fn precedence(&self) -> u8 {
        match self {
            PExpr::Add(..) | PExpr::Sub(..) => 1,
            PExpr::Mul(..) | PExpr::Div(..) => 2,
            PExpr::Neg(..) => 3,
            PExpr::Pow(..) => 4,
            PExpr::Num(_) | PExpr::Pi | PExpr::Param(_) | PExpr::Call(..) => 5,
        }
    }
}

/// Whether the digits before any exponent are all zero.
fn mantissa_is_zero(text: &str) -> bool {
    let mantissa = text.split(['e', 'E']).next().unwrap_or(text);
    !mantissa.is_empty() && mantissa.chars().all(|c| c == '0' || c == '.')
}

/// Writes `e`, in parentheses when it binds looser than `min`.
fn write_operand(f: &mut fmt::Formatter<'_>, e: &PExpr, min: u8) -> fmt::Result {
    if e.precedence() < min {
        write!(f, "({e})")
    } else {
        write!(f, "{e}")
    }
}

impl fmt::Display for PExpr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PExpr::Num(text) => f.write_str(text),
            PExpr::Pi => f.write_str("pi"),
            PExpr::Param(name) => f.write_str(name),
            // `-(-a)` rather than `--a`, and `-(a*b)` since `-a*b` reads as `(-a)*b`.
            PExpr::Neg(a) => {
                f.write_str("-")?;
                write_operand(f, a, 4)
            }
            // Left operands may be as loose as the operator (left associativity); right ones
            // must bind strictly tighter, and a leading minus there gets parentheses too.
            PExpr::Add(a, b) | PExpr::Sub(a, b) => {
                write_operand(f, a, 1)?;
                f.write_str(if matches!(self, PExpr::Add(..)) {
                    " + "
                } else {
                    " - "
                })?;
                if matches!(**b, PExpr::Neg(_)) {
                    write!(f, "({b})")
                } else {
                    write_operand(f, b, 2)
                }
            }
            PExpr::Mul(a, b) => {
                write_operand(f, a, 2)?;
                f.write_str("*")?;
                write_operand(f, b, 4)
            }
            PExpr::Div(a, b) => {
                write_operand(f, a, 2)?;
                f.write_str("/")?;
                write_operand(f, b, 4)
            }
            PExpr::Pow(a, b) => {
                write_operand(f, a, 5)?;
                f.write_str("^")?;
                write_operand(f, b, 4)
            }
            PExpr::Call(func, a) => write!(f, "{}({a})", func.name()),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum TokKind {
    Num(String),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
}

impl fmt::Display for TokKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TokKind::Num(n) => write!(f, "number `{n}`"),
            TokKind::Ident(n) => write!(f, "name `{n}`"),
            TokKind::Plus => f.write_str("`+`"),
            TokKind::Minus => f.write_str("`-`"),
            TokKind::Star => f.write_str("`*`"),
            TokKind::Slash => f.write_str("`/`"),
            TokKind::Caret => f.write_str("`^`"),
            TokKind::LParen => f.write_str("`(`"),
            TokKind::RParen => f.write_str("`)`"),
        }
    }
}

#[derive(Clone, Debug)]
struct Token {
    kind: TokKind,
    offset: usize,
}

/// The byte offsets of every name (parameter, function or `pi`) in `text`, in order; empty if
/// `text` does not lex. Lets callers point at a parameter inside an expression string.
pub(crate) fn name_offsets(text: &str) -> Vec<(String, usize)> {
    lex(text)
        .map(|tokens| {
            tokens
                .into_iter()
                .filter_map(|t| match t.kind {
                    TokKind::Ident(name) => Some((name, t.offset)),
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default()
}

fn lex(text: &str) -> Result<Vec<Token>, PExprError> {
    let bytes = text.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        let simple = match c {
            b'+' => Some(TokKind::Plus),
            b'-' => Some(TokKind::Minus),
            b'*' => Some(TokKind::Star),
            b'/' => Some(TokKind::Slash),
            b'^' => Some(TokKind::Caret),
            b'(' => Some(TokKind::LParen),
            b')' => Some(TokKind::RParen),
            _ => None,
        };
        if let Some(kind) = simple {
            tokens.push(Token {
                kind,
                offset: start,
            });
            i += 1;
        } else if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == b'.' {
            i = lex_number(bytes, i)?;
            tokens.push(Token {
                kind: TokKind::Num(text[start..i].to_owned()),
                offset: start,
            });
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            tokens.push(Token {
                kind: TokKind::Ident(text[start..i].to_owned()),
                offset: start,
            });
        } else {
            let ch = text[start..].chars().next().unwrap_or('?');
            return Err(PExprError {
                offset: start,
                message: format!("unexpected character `{ch}`"),
            });
        }
    }
    Ok(tokens)
}

/// Scans a number starting at `i`; returns the offset just past it.
fn lex_number(bytes: &[u8], mut i: usize) -> Result<usize, PExprError> {
    let digits = |i: &mut usize| {
        let start = *i;
        while *i < bytes.len() && bytes[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > start
    };
    if !digits(&mut i) {
        return Err(PExprError {
            offset: i,
            message: "a number must start with a digit (write `0.5`, not `.5`)".to_owned(),
        });
    }
    if i < bytes.len() && bytes[i] == b'.' {
        i += 1;
        if !digits(&mut i) {
            return Err(PExprError {
                offset: i,
                message: "expected a digit after the decimal point".to_owned(),
            });
        }
    }
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        i += 1;
        if i < bytes.len() && (bytes[i] == b'+' || bytes[i] == b'-') {
            i += 1;
        }
        if !digits(&mut i) {
            return Err(PExprError {
                offset: i,
                message: "expected the digits of an exponent".to_owned(),
            });
        }
    }
    if i < bytes.len() && (bytes[i].is_ascii_alphabetic() || bytes[i] == b'_' || bytes[i] == b'.') {
        return Err(PExprError {
            offset: i,
            message: "unexpected character right after a number (a `*` missing?)".to_owned(),
        });
    }
    Ok(i)
}

/// Deepest nesting (parentheses, calls, signs, exponents) the parser accepts.
const MAX_DEPTH: usize = 200;

/// Deepest expression tree the parser builds. Everything downstream (evaluation, printing,
/// the symbolic lowering) recurses over the tree, so this bounds their stack use.
pub const MAX_TREE_DEPTH: usize = 400;

/// Chains of `+ -` (or `* /`) up to this many operands keep the left-associative shape they
/// were written in; longer ones are regrouped into a balanced tree.
const LEFT_CHAIN: usize = 16;

/// A balanced tree of `join` over `items` (non-empty), with its depth.
fn balanced(
    mut items: Vec<(PExpr, usize)>,
    join: fn(Box<PExpr>, Box<PExpr>) -> PExpr,
) -> (PExpr, usize) {
    // Pairwise joins, level by level: no recursion, depth ceil(log2 n) above the operands.
    while items.len() > 1 {
        let mut next = Vec::with_capacity(items.len().div_ceil(2));
        let mut it = items.into_iter();
        while let Some((a, da)) = it.next() {
            match it.next() {
                Some((b, db)) => next.push((join(Box::new(a), Box::new(b)), da.max(db) + 1)),
                None => next.push((a, da)),
            }
        }
        items = next;
    }
    items.pop().expect("a chain has a first operand")
}

/// The start of an expression's text for a message: the whole text when short, else its
/// first characters and its length.
pub fn excerpt(text: &str) -> String {
    const SHOWN: usize = 60;
    if text.chars().count() <= SHOWN + 20 {
        return text.to_owned();
    }
    let head: String = text.chars().take(SHOWN).collect();
    format!("{head}... ({} characters)", text.chars().count())
}

struct Parser<'t> {
    tokens: &'t [Token],
    pos: usize,
    depth: usize,
    /// Length of the text, the offset reported for "unexpected end".
    end: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn eat(&mut self, kind: &TokKind) -> bool {
        if self.peek().is_some_and(|t| &t.kind == kind) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    /// A sum: `term (('+' | '-') term)*`. Short chains are left associative as written; a
    /// long one is regrouped into a balanced tree of its terms (`a - b` as `a + (-b)`), so
    /// that a sum of 30,000 terms is a tree of depth ~16, not 30,000.
    fn expr(&mut self) -> Result<(PExpr, usize), PExprError> {
        let start = self.peek().map_or(self.end, |t| t.offset);
        let first = self.term()?;
        let mut terms = vec![(true, first)];
        loop {
            let plus = if self.eat(&TokKind::Plus) {
                true
            } else if self.eat(&TokKind::Minus) {
                false
            } else {
                break;
            };
            terms.push((plus, self.term()?));
        }
        self.chain(terms, start, true)
    }

    /// A product: `unary (('*' | '/') unary)*`, regrouped like [`Parser::expr`] when long.
    fn term(&mut self) -> Result<(PExpr, usize), PExprError> {
        let start = self.peek().map_or(self.end, |t| t.offset);
        let first = self.unary()?;
        let mut factors = vec![(true, first)];
        loop {
            let times = if self.eat(&TokKind::Star) {
                true
            } else if self.eat(&TokKind::Slash) {
                false
            } else {
                break;
            };
            factors.push((times, self.unary()?));
        }
        self.chain(factors, start, false)
    }

    /// Joins a chain of operands of one precedence level (`+ -` when `is_sum`, else `* /`;
    /// each operand's flag: `+` or `*` before it), checking the depth of the tree.
    fn chain(
        &self,
        items: Vec<(bool, (PExpr, usize))>,
        start: usize,
        is_sum: bool,
    ) -> Result<(PExpr, usize), PExprError> {
        type Op = fn(Box<PExpr>, Box<PExpr>) -> PExpr;
        let (join, inverse): (Op, Op) = if is_sum {
            (PExpr::Add, PExpr::Sub)
        } else {
            (PExpr::Mul, PExpr::Div)
        };
        let (expr, depth) = if items.len() <= LEFT_CHAIN {
            let mut it = items.into_iter();
            let (_, (mut acc, mut depth)) = it.next().expect("a chain has a first operand");
            for (direct, (e, d)) in it {
                let op = if direct { join } else { inverse };
                acc = op(Box::new(acc), Box::new(e));
                depth = depth.max(d) + 1;
            }
            (acc, depth)
        } else {
            // In the order written, each inverse operand as its own term (`-b`, `1/b`), so
            // that floating-point evaluation meets the same partial results as written.
            let operands = items
                .into_iter()
                .map(|(direct, (e, d))| {
                    if direct {
                        (e, d)
                    } else if is_sum {
                        (PExpr::Neg(Box::new(e)), d + 1)
                    } else {
                        (
                            PExpr::Div(Box::new(PExpr::Num("1".to_owned())), Box::new(e)),
                            d + 1,
                        )
                    }
                })
                .collect();
            balanced(operands, join)
        };
        if depth > MAX_TREE_DEPTH {
            return Err(PExprError {
                offset: start,
                message: format!(
                    "expression too deeply nested (its operations nest more than \
                     {MAX_TREE_DEPTH} levels)"
                ),
            });
        }
        Ok((expr, depth))
    }

    /// Every kind of nesting (parentheses, calls, signs, exponents) recurses through here, so
    /// the depth limit here keeps absurd input from overflowing the stack.
    fn unary(&mut self) -> Result<(PExpr, usize), PExprError> {
        if self.depth >= MAX_DEPTH {
            return Err(PExprError {
                offset: self.peek().map_or(self.end, |t| t.offset),
                message: format!("expression nested more than {MAX_DEPTH} levels deep"),
            });
        }
        self.depth += 1;
        let result = if self.eat(&TokKind::Minus) {
            self.unary().map(|(e, d)| (PExpr::Neg(Box::new(e)), d + 1))
        } else if self.eat(&TokKind::Plus) {
            self.unary()
        } else {
            self.power()
        };
        self.depth -= 1;
        result
    }

    fn power(&mut self) -> Result<(PExpr, usize), PExprError> {
        let (base, d) = self.atom()?;
        if self.eat(&TokKind::Caret) {
            let (exp, e) = self.unary()?;
            Ok((PExpr::Pow(Box::new(base), Box::new(exp)), d.max(e) + 1))
        } else {
            Ok((base, d))
        }
    }

    fn atom(&mut self) -> Result<(PExpr, usize), PExprError> {
        let Some(tok) = self.peek().cloned() else {
            return Err(PExprError {
                offset: self.end,
                message: "unexpected end of expression; expected a number, a name or `(`"
                    .to_owned(),
            });
        };
        self.pos += 1;
        match tok.kind {
            TokKind::Num(text) => Ok((PExpr::Num(text), 1)),
            TokKind::LParen => {
                let inner = self.expr()?;
                self.close_paren(tok.offset)?;
                Ok(inner)
            }
            TokKind::Ident(name) => {
                let called = self.eat(&TokKind::LParen);
                match (Func::from_name(&name), called) {
                    (Some(func), true) => {
                        let (arg, d) = self.expr()?;
                        self.close_paren(tok.offset)?;
                        Ok((PExpr::Call(func, Box::new(arg)), d + 1))
                    }
                    (Some(_), false) => Err(PExprError {
                        offset: tok.offset,
                        message: format!("function `{name}` must be called: `{name}(...)`"),
                    }),
                    (None, true) => Err(PExprError {
                        offset: tok.offset,
                        message: format!(
                            "unknown function `{name}`; the functions are sin, cos, tan, sqrt"
                        ),
                    }),
                    (None, false) if name == "pi" => Ok((PExpr::Pi, 1)),
                    (None, false) => Ok((PExpr::Param(name), 1)),
                }
            }
            other => Err(PExprError {
                offset: tok.offset,
                message: format!("unexpected {other}; expected a number, a name or `(`"),
            }),
        }
    }

    fn close_paren(&mut self, open: usize) -> Result<(), PExprError> {
        if self.eat(&TokKind::RParen) {
            return Ok(());
        }
        match self.peek() {
            Some(tok) => Err(PExprError {
                offset: tok.offset,
                message: format!("unexpected {}; expected `)`", tok.kind),
            }),
            None => Err(PExprError {
                offset: open,
                message: "unclosed `(`".to_owned(),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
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
                    assert!(err.message.contains(phrase), "message for `{text}`: {err}");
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
        assert!(e("1/z").is_err_and(|m| m.contains("division by zero")));
        assert!(e("sqrt(-a)").is_err_and(|m| m.contains("square root")));
        assert!(e("b").is_err_and(|m| m.contains("unknown parameter `b`")));
        assert!(e("z^-1").is_err_and(|m| m.contains("division by zero")));
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        let deep = format!("{}1{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(PExpr::parse(&deep).is_err_and(|e| e.message.contains("nested")));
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
                prop::sample::select(vec!["a", "m1", "l_2"])
                    .prop_map(|s| PExpr::Param(s.to_owned())),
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
}
