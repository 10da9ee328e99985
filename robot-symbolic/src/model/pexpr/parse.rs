//! The parser of parameter expressions (the grammar is in the module documentation of
//! [`super`]).

use super::lex::{TokKind, Token, lex};
use super::{Func, PExpr};

/// A syntax error in a parameter expression.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("at offset {offset}: {kind}")]
pub struct PExprError {
    /// Byte offset into the expression text where the problem is.
    pub offset: usize,
    /// What is wrong.
    pub kind: PExprErrorKind,
}

/// What is wrong in a [`PExprError`]. A token is named as the messages show it: `` `*` ``,
/// ``name `a` ``, ``number `2` ``.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PExprErrorKind {
    /// A character that starts no token.
    #[error("unexpected character `{0}`")]
    UnexpectedCharacter(char),
    /// A number starting with its decimal point.
    #[error("a number must start with a digit (write `0.5`, not `.5`)")]
    NoLeadingDigit,
    /// A decimal point without digits after it.
    #[error("expected a digit after the decimal point")]
    NoDigitAfterPoint,
    /// An exponent marker without digits after it.
    #[error("expected the digits of an exponent")]
    NoExponentDigits,
    /// A letter, `_` or `.` right after a number.
    #[error("unexpected character right after a number (a `*` missing?)")]
    CharacterAfterNumber,
    /// A token after a complete expression.
    #[error("unexpected {0} after a complete expression")]
    TrailingToken(String),
    /// A tree deeper than [`MAX_TREE_DEPTH`].
    #[error(
        "expression too deeply nested (its operations nest more than {} levels)",
        MAX_TREE_DEPTH
    )]
    TreeTooDeep,
    /// Parentheses, calls, signs or exponents nested deeper than the parser goes.
    #[error("expression nested more than {} levels deep", MAX_DEPTH)]
    NestedTooDeep,
    /// The text ends where an operand should come.
    #[error("unexpected end of expression; expected a number, a name or `(`")]
    UnexpectedEnd,
    /// A function named without its call.
    #[error("function `{0}` must be called: `{0}(...)`")]
    FunctionNotCalled(String),
    /// A call of a function that does not exist.
    #[error("unknown function `{0}`; the functions are sin, cos, tan, sqrt")]
    UnknownFunction(String),
    /// A token where an operand should come.
    #[error("unexpected {0}; expected a number, a name or `(`")]
    ExpectedOperand(String),
    /// A token where a `)` should come.
    #[error("unexpected {0}; expected `)`")]
    ExpectedCloseParen(String),
    /// A `(` the text never closes.
    #[error("unclosed `(`")]
    UnclosedParen,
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
                kind: PExprErrorKind::TrailingToken(tok.kind.to_string()),
            }),
        }
    }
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
                kind: PExprErrorKind::TreeTooDeep,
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
                kind: PExprErrorKind::NestedTooDeep,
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
                kind: PExprErrorKind::UnexpectedEnd,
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
                        kind: PExprErrorKind::FunctionNotCalled(name),
                    }),
                    (None, true) => Err(PExprError {
                        offset: tok.offset,
                        kind: PExprErrorKind::UnknownFunction(name),
                    }),
                    (None, false) if name == "pi" => Ok((PExpr::Pi, 1)),
                    (None, false) => Ok((PExpr::Param(name), 1)),
                }
            }
            other => Err(PExprError {
                offset: tok.offset,
                kind: PExprErrorKind::ExpectedOperand(other.to_string()),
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
                kind: PExprErrorKind::ExpectedCloseParen(tok.kind.to_string()),
            }),
            None => Err(PExprError {
                offset: open,
                kind: PExprErrorKind::UnclosedParen,
            }),
        }
    }
}
