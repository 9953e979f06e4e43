//! Many visits at once: the demonstrators take turns, records (and sensor
//! logs) go to a folder, measures add up. What `hri sim` calls.

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use hri_shared::config::StoreLayout;

use crate::human::HumanClerk;
use crate::interpret::Interpreter;
use crate::mcap_out::{LogError, write_mcap};
use crate::measures::Measures;
use crate::params::SimParams;
use crate::phrases::Style;
use crate::session::{SessionOutput, Visit, run_session};

/// Writing a run's output failed; the path says which file.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A record file or folder could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A sensor log could not be written.
    #[error("{}: {source}", path.display())]
    Log {
        /// The log file.
        path: PathBuf,
        /// Why it could not be written.
        source: LogError,
    },
}

/// The simulated human clerk serving visit `index` (demonstrators rotate).
pub fn human_clerk(store: &StoreLayout, params: &SimParams, seed: u64, index: u64) -> HumanClerk {
    let styles = Style::demonstrators();
    let turn = (index % styles.len() as u64) as usize;
    let mut style = styles[turn].clone();
    let orders = &store.catalog.domain().feature_orders;
    if !orders.is_empty() {
        style.feature_order = orders[turn % orders.len()].clone();
    }
    let clerk_seed = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(index);
    HumanClerk::new(store, params, style, clerk_seed)
}

/// Visit `index` served by a simulated human clerk.
pub fn human_session(
    store: &StoreLayout,
    params: &SimParams,
    interp: &Interpreter,
    seed: u64,
    index: u64,
    logs: bool,
) -> SessionOutput {
    let mut clerk = human_clerk(store, params, seed, index);
    let visit = Visit {
        store,
        params,
        interpreter: interp,
        seed,
        index,
        logs,
    };
    run_session(&visit, &mut clerk)
}

/// `n` human-human records of `store` in memory (no files, no logs), for
/// tests and tools that need data.
pub fn human_sessions(
    store: &StoreLayout,
    params: &SimParams,
    n: u64,
    seed: u64,
) -> Vec<hri_shared::record::Session> {
    let interp = Interpreter::new(&store.catalog);
    (0..n)
        .map(|i| human_session(store, params, &interp, seed, i, false).session)
        .collect()
}

/// Writes `sessions` human-human visits to `out` (`NNNNN.jsonl`, and
/// `NNNNN.mcap` with `logs`); `progress` is called after each.
pub fn generate(
    store: &StoreLayout,
    params: &SimParams,
    sessions: u64,
    seed: u64,
    out: &Path,
    logs: bool,
    mut progress: impl FnMut(u64),
) -> Result<Measures, SimError> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| SimError::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let interp = Interpreter::new(&store.catalog);
    let mut total = Measures::default();
    for index in 0..sessions {
        let o = human_session(store, params, &interp, seed, index, logs);
        total.add(&o.measures);
        let path = out.join(format!("{index:05}.jsonl"));
        hri_shared::record::write_session_file(&path, &o.session).map_err(io(&path))?;
        if let Some(log) = &o.log {
            let path = out.join(format!("{index:05}.mcap"));
            let f = std::fs::File::create(&path).map_err(io(&path))?;
            write_mcap(log, &params.tracker, BufWriter::new(f))
                .map_err(|source| SimError::Log { path, source })?;
        }
        progress(index + 1);
    }
    Ok(total)
}
