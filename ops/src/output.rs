//! Output for people and for scripts. With `--json` a command prints its
//! summary as one JSON document on stdout and everything meant for a
//! person (progress, notes, the story) on stderr, so `hri ... --json | jq`
//! always reads exactly one document. Exit codes are documented in
//! docs/commands.md: 0 done, 1 the command ran and failed (or found
//! problems), 2 the input was wrong (arguments, a config or input file).

use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

static JSON: AtomicBool = AtomicBool::new(false);

/// Exit code of a command whose input (arguments, files) was unusable.
pub const INPUT_ERROR: u8 = 2;

/// Turns machine-readable output on for this process.
pub fn set_json(on: bool) {
    JSON.store(on, Ordering::Relaxed);
}

/// Whether `--json` was given.
pub fn json() -> bool {
    JSON.load(Ordering::Relaxed)
}

static STDOUT_TAKEN: AtomicBool = AtomicBool::new(false);

/// Says that stdout carries the command's data (an `--out -`), so lines
/// for people go to stderr.
pub fn take_stdout() {
    STDOUT_TAKEN.store(true, Ordering::Relaxed);
}

/// Whether people's lines go to stderr: `--json`, or stdout taken.
pub fn quiet_stdout() -> bool {
    json() || STDOUT_TAKEN.load(Ordering::Relaxed)
}

/// Prints `value`, a JSON object, as the command's one document, with
/// `format` (e.g. `hri.cli.records-stats/1`, docs/cli.md) as its first key
/// so a script can tell versions apart.
pub fn print_json<T: Serialize>(format: &str, value: &T) {
    let mut doc = serde_json::Map::new();
    doc.insert("format".into(), format.into());
    match serde_json::to_value(value) {
        Ok(serde_json::Value::Object(m)) => doc.extend(m),
        Ok(other) => {
            doc.insert("data".into(), other);
        }
        Err(e) => panic!("cannot serialize the {format} document: {e}"),
    }
    println!("{}", serde_json::Value::Object(doc));
}

/// A line for a person: stdout normally, stderr under `--json`.
#[macro_export]
macro_rules! say {
    ($($arg:tt)*) => {
        if $crate::output::quiet_stdout() {
            eprintln!($($arg)*);
        } else {
            println!($($arg)*);
        }
    };
}

/// Marks an error as the caller's input being wrong (exit 2), as opposed
/// to the command failing while it ran (exit 1).
#[derive(Debug)]
pub struct InputError(pub String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Whether `e` is about the input: a marked [`InputError`], a
/// configuration file, a record or scene that does not parse, or a file
/// that is not there.
pub fn is_input_error(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.is::<InputError>()
            || c.is::<hri_shared::config::ConfigError>()
            || c.is::<hri_shared::record::RecordError>()
            || c.is::<hri_shared::deictic::SceneFormatError>()
            || c.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::NotFound)
    })
}
