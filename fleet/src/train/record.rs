//! The run record (`<data_dir>/runs/<id>.json`, docs/config.md): what a
//! training run trained and judged on, with which settings, what the gate
//! decided; read by `hri fleet runs` and the schedule, and the training
//! curve drawn beside it.

use std::path::{Path, PathBuf};

use hri_policies::nn::EpochReport;
use hri_policies::predict::FitConfig;
use hri_shared::durable;
use serde::{Deserialize, Serialize};

use super::TrainError;
use crate::gate::{GateReport, Score};
use crate::schedule::Trigger;

/// What a run trained and judged on (`data` of the run record).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunData {
    /// Sessions the run considered (after the window).
    pub sessions: usize,
    /// Of those, trained on.
    pub train_sessions: usize,
    /// Of those, held out for the gate.
    pub held_out: usize,
    /// Store ids the sessions came from, sorted.
    pub stores: Vec<String>,
    /// Training sessions in the store before the window: what the
    /// schedule's "new sessions since the last run" counts from. Absent in
    /// records before format 2.
    #[serde(default)]
    pub available: Option<usize>,
    /// Session ids the candidate was trained on, so a later gate never
    /// scores this model on them. Absent before format 2.
    #[serde(default)]
    pub trained_on: Option<Vec<String>>,
}

/// A run's settings (`parameters` of the run record), so a run can be repeated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunParams {
    /// The predictor's name (`nb-1` ... `dnn-3-am`).
    pub predictor: String,
    /// Share of the stable held-out partition.
    pub holdout: f64,
    /// Seed of the fit.
    pub seed: u64,
    /// The gate's margin.
    pub max_drop: f64,
    /// The gate's other settings; absent before format 2.
    #[serde(default)]
    pub min_points: Option<usize>,
    /// The gate's significance level; absent before format 2.
    #[serde(default)]
    pub alpha: Option<f64>,
    /// Robot-served sessions were trained on.
    pub include_robot_sessions: bool,
    /// Most recent sessions trained on (0: all); absent in older records.
    #[serde(default)]
    pub window: usize,
    /// The fit settings.
    pub fit: FitConfig,
}

/// The file `<data_dir>/runs/<id>.json`: everything needed to see why a
/// model was or was not promoted (`docs/config.md`, run records).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// [`RUN_RECORD_FORMAT`]; records without it are format 1.
    #[serde(default = "format_1")]
    pub format: u32,
    /// `run-NNNNN`, also the file name.
    pub id: String,
    /// Why it ran.
    pub trigger: Trigger,
    /// Unix seconds.
    pub started_at: f64,
    /// Wall time of the whole run, seconds.
    pub duration_secs: f64,
    /// The sessions used.
    pub data: RunData,
    /// The settings used.
    pub parameters: RunParams,
    /// The candidate's held-out score, `None` when the run failed before scoring.
    pub candidate: Option<Score>,
    /// Production's score on the same points, `None` without a production model.
    pub production: Option<Score>,
    /// The candidate was stored and rolled out.
    pub promoted: bool,
    /// The registry version of the promoted candidate.
    pub version: Option<String>,
    /// The gate's (or the failure's) reason, for a person.
    pub reason: String,
    /// What the gate compared and decided; absent before format 2.
    #[serde(default)]
    pub gate: Option<GateReport>,
    /// The candidate's training curve, one entry per epoch (the neural
    /// predictors; empty for the others); drawn as `runs/<id>-training.svg`.
    /// Absent before format 3.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub training_curve: Vec<EpochReport>,
}

/// Format 2 added `data.available`, `data.trained_on`, the gate's
/// settings and `gate`, and renamed the scores' `exact`/`accuracy` to
/// `agreeing`/`agreement` (read under either name); format 3 added
/// `training_curve`; format 4 added to `parameters.fit` the text models'
/// document cap (`max_docs`) and the nets' `train.dropout` (read with
/// their defaults when absent, which is what earlier formats trained with).
pub const RUN_RECORD_FORMAT: u32 = 4;

fn format_1() -> u32 {
    1
}

/// The file `hri fleet runs` lists with a run: its training curve.
pub fn curve_path(data_dir: &Path, id: &str) -> PathBuf {
    data_dir.join("runs").join(format!("{id}-training.svg"))
}

/// Draws the run's training curve (loss and validation accuracy per
/// epoch) beside its record. A plot that cannot be written is only
/// logged: the record is what the learner relies on.
pub(super) fn write_curve(data_dir: &Path, rec: &RunRecord) {
    if rec.training_curve.is_empty() {
        return;
    }
    let path = curve_path(data_dir, &rec.id);
    let svg = curve_svg(rec);
    if let Err(e) = durable::write_atomic(&path, svg.as_bytes()) {
        tracing::warn!("training curve {}: {e}", path.display());
    }
}

fn curve_svg(rec: &RunRecord) -> String {
    use crate::plot::{LineChart, Series};
    let per_epoch = |f: &dyn Fn(&EpochReport) -> Option<f32>| -> Vec<(f64, f64)> {
        rec.training_curve
            .iter()
            .filter_map(|e| f(e).map(|v| (e.epoch as f64, f64::from(v))))
            .collect()
    };
    let mut chart = LineChart::new(
        format!(
            "{}: {} training ({} sessions)",
            rec.id, rec.parameters.predictor, rec.data.train_sessions
        ),
        "epoch",
        "loss / accuracy",
    );
    chart.series = [
        Series::new("training loss", per_epoch(&|e| Some(e.train_loss))),
        Series::new("validation loss", per_epoch(&|e| e.val_loss)),
        Series::new("validation accuracy", per_epoch(&|e| e.val_accuracy)),
    ]
    .into_iter()
    .filter(|s| !s.points.is_empty())
    .collect();
    chart.to_svg()
}

/// Writes `<data_dir>/runs/<id>.json` atomically.
pub fn write_record(data_dir: &Path, rec: &RunRecord) -> Result<(), TrainError> {
    let path = data_dir.join("runs").join(format!("{}.json", rec.id));
    let json = hri_shared::encode::json_pretty(rec);
    durable::write_atomic(&path, &json).map_err(|source| TrainError::Record { path, source })
}

/// Run records, oldest first.
pub fn read_records(data_dir: &Path) -> Vec<RunRecord> {
    let Ok(rd) = std::fs::read_dir(data_dir.join("runs")) else {
        return Vec::new();
    };
    let mut out: Vec<RunRecord> = rd
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "json"))
        .filter_map(|e| serde_json::from_slice(&std::fs::read(e.path()).ok()?).ok())
        .collect();
    out.sort_by(|a, b| a.id.cmp(&b.id));
    out
}
