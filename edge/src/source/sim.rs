//! The in-process simulator as a source: simulated human-human visits
//! rendered to their MCAP sensor logs in memory and replayed through the
//! same sanitizer as a file, so `hri edge --source sim` and the demo run
//! the exact path a real shop's recording takes.

use std::io::Cursor;
use std::ops::Range;

use hri_shared::config::StoreLayout;
use hri_sim::{Interpreter, SimParams, human_session, write_mcap};

use super::{Pacing, ReplaySource, Source, SourceOptions};
use crate::log::{LogContents, parse_log};

/// A simulated visit's log could not be made.
#[derive(Debug, thiserror::Error)]
#[error("simulated visit {index}: {message}")]
pub struct SimSourceError {
    /// Which visit of the run.
    pub index: u64,
    /// What failed.
    pub message: String,
}

/// The sensor log of simulated visit `index` of `seed`.
pub fn sim_log(
    store: &StoreLayout,
    params: &SimParams,
    interp: &Interpreter,
    seed: u64,
    index: u64,
) -> Result<LogContents, SimSourceError> {
    let err = |message: String| SimSourceError { index, message };
    let out = human_session(store, params, interp, seed, index, true);
    let log = out
        .log
        .ok_or_else(|| err("the simulator wrote no log".into()))?;
    let mut bytes = Cursor::new(Vec::new());
    write_mcap(&log, &params.tracker, &mut bytes).map_err(|e| err(e.to_string()))?;
    parse_log(bytes.get_ref()).map_err(|e| err(e.to_string()))
}

/// One replay source per simulated visit in `indices`.
pub fn sim_sources(
    store: &StoreLayout,
    params: &SimParams,
    seed: u64,
    indices: Range<u64>,
    pacing: Pacing,
    opts: SourceOptions,
) -> Result<Vec<Source>, SimSourceError> {
    let interp = Interpreter::new(&store.catalog);
    indices
        .map(|i| {
            let log = sim_log(store, params, &interp, seed, i)?;
            Ok(Source::Replay(ReplaySource::new(log, pacing, opts)))
        })
        .collect()
}
