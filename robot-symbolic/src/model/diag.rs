//! Diagnostics with file, line and column, and their collection.

use std::fmt;
use std::ops::Range;

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Severity {
    /// The model is rejected.
    Error,
    /// The model is accepted, but something looks wrong.
    Warning,
}

impl fmt::Display for Severity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        })
    }
}

/// One message about a model file, located at a line and column.
///
/// `Display` gives `{path}:{line}:{column}: {message}`; [`Diagnostic::report`] adds the
/// severity (`{path}:{line}:{column}: error: {message}`). Line and column are 1-based, the
/// column counted in characters; both are 0 for a message about the file as a whole (e.g. it
/// cannot be read), and then the position is left out of the text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The model file's path, as given by the caller.
    pub path: String,
    /// 1-based line (0: the whole file).
    pub line: usize,
    /// 1-based column in characters (0: the whole file).
    pub column: usize,
    /// What is wrong, and where in the model (e.g. "joint 2: missing field `mass`").
    pub message: String,
    /// Error or warning.
    pub severity: Severity,
    /// Byte range in the source the message is about (empty for whole-file messages).
    pub span: Range<usize>,
}

impl Diagnostic {
    /// The full one-line text: `{path}:{line}:{column}: {severity}: {message}`.
    pub fn report(&self) -> String {
        format!("{}: {}: {}", self.location(), self.severity, self.message)
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    fn location(&self) -> String {
        if self.line == 0 {
            self.path.clone()
        } else {
            format!("{}:{}:{}", self.path, self.line, self.column)
        }
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location(), self.message)
    }
}

/// The errors that made a model file be rejected, in source order; never empty.
///
/// `Display` prints one `{path}:{line}:{column}: error: {message}` line per error.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelErrors(pub Vec<Diagnostic>);

impl fmt::Display for ModelErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            f.write_str(&d.report())?;
        }
        Ok(())
    }
}

impl std::error::Error for ModelErrors {}

/// Turns byte offsets of one source text into 1-based line and column.
pub(crate) struct LineIndex<'s> {
    source: &'s str,
    /// Byte offset of the start of every line.
    starts: Vec<usize>,
}

impl<'s> LineIndex<'s> {
    pub(crate) fn new(source: &'s str) -> Self {
        let mut starts = vec![0];
        starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { source, starts }
    }

    /// 1-based (line, column in characters) of `offset`, clamped to the text.
    pub(crate) fn line_col(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.source.len());
        while !self.source.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset);
        let start = self.starts[line - 1];
        (line, self.source[start..offset].chars().count() + 1)
    }

    /// The text of the line holding `offset`, from `offset` to the end of the line.
    pub(crate) fn rest_of_line(&self, offset: usize) -> &'s str {
        let offset = offset.min(self.source.len());
        let rest = self.source.get(offset..).unwrap_or("");
        rest.split('\n').next().unwrap_or("").trim_end_matches('\r')
    }
}

/// Collects diagnostics for one source, so that all problems are reported together.
pub(crate) struct Diags<'s> {
    path: String,
    index: LineIndex<'s>,
    pub(crate) list: Vec<Diagnostic>,
}

impl<'s> Diags<'s> {
    pub(crate) fn new(source: &'s str, path: &str) -> Self {
        Diags {
            path: path.to_owned(),
            index: LineIndex::new(source),
            list: Vec::new(),
        }
    }

    pub(crate) fn index(&self) -> &LineIndex<'s> {
        &self.index
    }

    pub(crate) fn make(
        &self,
        severity: Severity,
        span: Range<usize>,
        message: String,
    ) -> Diagnostic {
        let (line, column) = self.index.line_col(span.start);
        Diagnostic {
            path: self.path.clone(),
            line,
            column,
            message,
            severity,
            span,
        }
    }

    pub(crate) fn error(&mut self, span: Range<usize>, message: impl Into<String>) {
        let d = self.make(Severity::Error, span, message.into());
        self.list.push(d);
    }

    pub(crate) fn warning(&mut self, span: Range<usize>, message: impl Into<String>) {
        let d = self.make(Severity::Warning, span, message.into());
        self.list.push(d);
    }

    pub(crate) fn has_errors(&self) -> bool {
        self.list.iter().any(Diagnostic::is_error)
    }

    /// Splits into (errors, warnings), each sorted by position.
    pub(crate) fn finish(mut self) -> (Vec<Diagnostic>, Vec<Diagnostic>) {
        self.list.sort_by_key(|d| (d.span.start, d.line, d.column));
        self.list.into_iter().partition(Diagnostic::is_error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column() {
        let idx = LineIndex::new("ab\ncdé\n\nx");
        assert_eq!(idx.line_col(0), (1, 1));
        assert_eq!(idx.line_col(2), (1, 3));
        assert_eq!(idx.line_col(3), (2, 1));
        assert_eq!(idx.line_col(7), (2, 4));
        assert_eq!(idx.line_col(9), (4, 1));
        assert_eq!(idx.line_col(100), (4, 2));
        assert_eq!(idx.rest_of_line(4), "dé");
    }
}
