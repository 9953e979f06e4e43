//! The JSON Lines form of a record: parsing with errors that name the line
//! and field, writing that is byte-stable, and finding record files.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde_json::Value;

use super::{Action, Problem, RecordError, Session, SessionHeader, validate};

/// At most this many problems are listed for one file; the rest would only
/// repeat the first mistake.
const MAX_PROBLEMS: usize = 50;

/// Parses and validates the text of one record file.
pub fn parse_session(text: &str) -> Result<Session, Vec<Problem>> {
    let mut problems = Vec::new();
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let header = match lines.next() {
        None => {
            return Err(vec![Problem::new(
                1,
                "",
                "empty file: expected a header line",
            )]);
        }
        Some((n, line)) => parse_line::<SessionHeader>(n, line, &mut problems),
    };
    let mut actions = Vec::new();
    let mut blank_at = None;
    for (n, line) in lines {
        if line.trim().is_empty() {
            blank_at.get_or_insert(n);
            continue;
        }
        if let Some(b) = blank_at.take() {
            problems.push(Problem::new(b, "", "blank line inside the record"));
        }
        if let Some(a) = parse_line::<Action>(n, line, &mut problems) {
            actions.push((n, a));
        }
        if problems.len() >= MAX_PROBLEMS {
            break;
        }
    }
    let Some(header) = header else {
        return Err(problems);
    };
    // Semantic checks number actions by position; map back to file lines so
    // that a skipped blank line does not shift the numbers.
    let lines_of: Vec<usize> = actions.iter().map(|(n, _)| *n).collect();
    let session = Session {
        header,
        actions: actions.into_iter().map(|(_, a)| a).collect(),
    };
    for mut p in validate(&session) {
        if p.line >= 2 {
            p.line = lines_of.get(p.line - 2).copied().unwrap_or(p.line);
        }
        problems.push(p);
    }
    problems.sort_by_key(|p| p.line);
    problems.truncate(MAX_PROBLEMS);
    if problems.is_empty() {
        Ok(session)
    } else {
        Err(problems)
    }
}

fn parse_line<T: DeserializeOwned>(n: usize, line: &str, problems: &mut Vec<Problem>) -> Option<T> {
    let mut de = serde_json::Deserializer::from_str(line);
    match serde_path_to_error::deserialize::<_, T>(&mut de) {
        Ok(v) => match de.end() {
            Ok(()) => Some(v),
            Err(e) => {
                problems.push(Problem::new(n, "", strip_position(&e)));
                None
            }
        },
        Err(e) => {
            let path = e.path().to_string();
            let field = if path == "." { String::new() } else { path };
            let inner = e.into_inner();
            problems.push(Problem::new(n, field, strip_position(&inner)));
            None
        }
    }
}

/// serde_json appends "at line 1 column 40" for the line it was given; the
/// line is ours to say, the column is still worth keeping.
fn strip_position(e: &serde_json::Error) -> String {
    let msg = e.to_string();
    match msg.rfind(" at line ") {
        Some(i) => format!("{} (column {})", &msg[..i], e.column()),
        None => msg,
    }
}

/// Reads and validates one record file.
pub fn read_session(path: &Path) -> Result<Session, RecordError> {
    let text = std::fs::read_to_string(path).map_err(|source| RecordError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_session(&text).map_err(|problems| RecordError::Invalid {
        path: path.to_owned(),
        problems,
    })
}

/// One record file and what reading it gave.
pub type FileRead = (PathBuf, Result<Session, RecordError>);

/// Reads every record below the given files and folders, in path order,
/// with one result per file so that one bad file does not hide the rest.
pub fn read_sessions(paths: &[PathBuf]) -> Result<Vec<FileRead>, RecordError> {
    let files = collect_record_files(paths)?;
    Ok(files
        .into_iter()
        .map(|f| {
            let r = read_session(&f);
            (f, r)
        })
        .collect())
}

/// The record files named: files as given, folders searched recursively for
/// `*.jsonl`, sorted so that every run sees the same order.
pub fn collect_record_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, RecordError> {
    let mut out = Vec::new();
    for p in paths {
        let meta = std::fs::metadata(p).map_err(|source| RecordError::Io {
            path: p.clone(),
            source,
        })?;
        if meta.is_dir() {
            walk(p, &mut out)?;
        } else {
            out.push(p.clone());
        }
    }
    out.sort();
    out.dedup();
    Ok(out)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), RecordError> {
    let io = |source| RecordError::Io {
        path: dir.to_owned(),
        source,
    };
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.is_dir() {
            walk(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "jsonl") {
            out.push(path);
        }
    }
    Ok(())
}

/// The JSON Lines text of a record. Optional fields that are absent
/// (`truth`, `keywords`, unset parts of `truth`) are left out rather than
/// written as null, so simulator output stays readable; everything else is
/// written in the spec's field order.
pub fn write_session(session: &Session) -> String {
    let mut out = String::new();
    push_line(&mut out, &session.header);
    for a in &session.actions {
        push_line(&mut out, a);
    }
    out
}

/// Writes a record file atomically and durably (temporary file, fsync,
/// rename, folder fsync), so a crash never leaves half a record where a
/// reader would find it, and a returned write survives a power cut.
pub fn write_session_file(path: &Path, session: &Session) -> std::io::Result<()> {
    crate::durable::write_atomic(path, write_session(session).as_bytes())
}

fn push_line<T: serde::Serialize>(out: &mut String, v: &T) {
    // Serializing our own plain structs to a Value cannot fail.
    let mut value = serde_json::to_value(v).unwrap_or(Value::Null);
    if let Value::Object(map) = &mut value {
        if let Some(Value::Object(speech)) = map.get_mut("speech")
            && speech.get("keywords").is_some_and(Value::is_null)
        {
            speech.remove("keywords");
        }
        match map.get_mut("truth") {
            Some(Value::Null) => {
                map.remove("truth");
            }
            Some(Value::Object(truth)) => {
                truth.retain(|_, v| !(v.is_null() || v.as_array().is_some_and(Vec::is_empty)));
            }
            _ => {}
        }
    }
    out.push_str(&value.to_string());
    out.push('\n');
}
