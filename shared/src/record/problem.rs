//! What is wrong with a record, said so that a user can find and fix it:
//! the file, the line, the field and what was expected.

use std::fmt;
use std::path::PathBuf;

/// One problem at one place of a record. `line` counts from 1 with the
/// header as line 1, the same numbering an editor shows for the JSONL file
/// (a record decoded from the wire is numbered as if it had been written).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// 1-based line; 1 is the header.
    pub line: usize,
    /// Dotted path of the field, e.g. `customer.at`; empty for the whole line.
    pub field: String,
    /// What was expected and what was found.
    pub message: String,
}

impl Problem {
    /// A problem at `line` in `field` (empty: the whole line).
    pub fn new(line: usize, field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            line,
            field: field.into(),
            message: message.into(),
        }
    }
}

impl Problem {
    /// The field and the message, without the place.
    pub fn what(&self) -> String {
        if self.field.is_empty() {
            self.message.clone()
        } else {
            format!("`{}`: {}", self.field, self.message)
        }
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.what())
    }
}

/// Reading a record failed.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file or folder could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file was read but breaks the record rules.
    #[error("{}: {} problem(s):\n{}", path.display(), problems.len(), list(path, problems))]
    Invalid {
        /// The record file.
        path: PathBuf,
        /// At most 50, in line order.
        problems: Vec<Problem>,
    },
}

impl RecordError {
    /// The problems with their line numbers; empty for an I/O error.
    pub fn problems(&self) -> &[Problem] {
        match self {
            RecordError::Io { .. } => &[],
            RecordError::Invalid { problems, .. } => problems,
        }
    }
}

fn list(path: &std::path::Path, problems: &[Problem]) -> String {
    problems
        .iter()
        .map(|p| format!("  {}:{}: {}", path.display(), p.line, p.what()))
        .collect::<Vec<_>>()
        .join("\n")
}
