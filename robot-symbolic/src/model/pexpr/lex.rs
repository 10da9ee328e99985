//! The tokens of parameter expressions.

use super::parse::{PExprError, PExprErrorKind};
use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub(super) enum TokKind {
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
pub(super) struct Token {
    pub(super) kind: TokKind,
    pub(super) offset: usize,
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

pub(super) fn lex(text: &str) -> Result<Vec<Token>, PExprError> {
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
                kind: PExprErrorKind::UnexpectedCharacter(ch),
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
            kind: PExprErrorKind::NoLeadingDigit,
        });
    }
    if i < bytes.len() && bytes[i] == b'.' {
        i += 1;
        if !digits(&mut i) {
            return Err(PExprError {
                offset: i,
                kind: PExprErrorKind::NoDigitAfterPoint,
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
                kind: PExprErrorKind::NoExponentDigits,
            });
        }
    }
    if i < bytes.len() && (bytes[i].is_ascii_alphabetic() || bytes[i] == b'_' || bytes[i] == b'.') {
        return Err(PExprError {
            offset: i,
            kind: PExprErrorKind::CharacterAfterNumber,
        });
    }
    Ok(i)
}
