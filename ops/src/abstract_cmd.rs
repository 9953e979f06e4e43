//! `hri abstract`: sensor logs (MCAP) to session records, with a store
//! calibration fitted once (`--fit-calibration`) or loaded
//! (`--calibration`), and an optional comparison with the simulator's
//! records of the same sessions (`--compare-with`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use hri_edge::{Pacing, ReplaySource, SourceOptions};
use hri_policies::abstraction::{
    AbstractParams, AbstractionReport, SessionLog, StoreCalibration, abstract_session,
};
use hri_policies::motion::MotionConfig;
use hri_shared::config::StoreLayout;
use hri_shared::record;
use indicatif::{ProgressBar, ProgressStyle};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[derive(Args)]
pub struct AbstractArgs {
    /// The store layout (configs/stores/*.toml).
    #[arg(long)]
    store: PathBuf,
    /// Sensor logs (MCAP files, or folders of *.mcap).
    #[arg(required = true)]
    logs: Vec<PathBuf>,
    /// Folder for the records, one <log name>.jsonl per log.
    #[arg(long)]
    out: PathBuf,
    /// The calibration file: loaded, or written with --fit-calibration
    /// (default then: OUT/calibration.json).
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Fit the calibration on these logs first.
    #[arg(long)]
    fit_calibration: bool,
    /// Seed of the calibration's k-means and k-medoids.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Robot id, for logs where a robot served.
    #[arg(long)]
    robot: Option<String>,
    /// Folder of the simulator's records of the same sessions
    /// (<log name>.jsonl): print agreement figures.
    #[arg(long)]
    compare_with: Option<PathBuf>,
}

/// Every *.mcap named or inside a named folder, sorted within each folder.
pub fn mcap_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut v: Vec<PathBuf> = std::fs::read_dir(p)
                .with_context(|| format!("reading {}", p.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "mcap"))
                .collect();
            v.sort();
            out.extend(v);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// One log through the agent's sanitizer (truth left out).
pub fn read_session_log(path: &Path) -> Result<SessionLog> {
    let src = ReplaySource::open(path, Pacing::Fast, SourceOptions::default())?;
    let mut log = SessionLog::default();
    let stats = src.for_each(|m| log.push(&m));
    if stats.total_skipped() > 0 {
        tracing::info!(log = %path.display(), skipped = stats.total_skipped(), "messages skipped");
    }
    Ok(log)
}

fn bar(n: usize, what: &str) -> Result<ProgressBar> {
    let b = ProgressBar::new(n as u64);
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what} {{elapsed}} (eta {{eta}})"
        ))
        .context("progress bar template")?,
    );
    Ok(b)
}

pub fn run(a: AbstractArgs) -> Result<ExitCode> {
    let store = StoreLayout::load(&crate::configs::resolve(&a.store)?)?;
    let files = mcap_files(&a.logs)?;
    if files.is_empty() {
        bail!("no sensor logs (*.mcap) given");
    }
    let b = bar(files.len(), "logs read")?;
    let mut logs = Vec::with_capacity(files.len());
    for f in &files {
        match read_session_log(f) {
            Ok(l) => logs.push((f.clone(), l)),
            Err(e) => tracing::warn!("skipping {}: {e:#}", f.display()),
        }
        b.inc(1);
    }
    b.finish_and_clear();
    let cal_path = a
        .calibration
        .clone()
        .unwrap_or_else(|| a.out.join("calibration.json"));
    let cal = if a.fit_calibration {
        let mut rng = ChaCha8Rng::seed_from_u64(a.seed);
        let only: Vec<SessionLog> = logs.iter().map(|(_, l)| l.clone()).collect();
        let cal = StoreCalibration::fit(&store, &only, &MotionConfig::default(), &mut rng)?;
        if let Some(d) = cal_path.parent() {
            std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
        }
        std::fs::write(&cal_path, cal.to_json())
            .with_context(|| format!("writing {}", cal_path.display()))?;
        println!(
            "calibration fitted on {} logs written to {}",
            logs.len(),
            cal_path.display()
        );
        cal
    } else {
        let Some(p) = &a.calibration else {
            bail!("give --calibration FILE, or --fit-calibration to fit one on these logs");
        };
        let bytes = std::fs::read(p).with_context(|| format!("reading {}", p.display()))?;
        StoreCalibration::from_json(&bytes, &store.store)
            .with_context(|| format!("loading {}", p.display()))?
    };
    let params = AbstractParams {
        robot: a.robot.clone(),
        ..AbstractParams::default()
    };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut report = AbstractionReport::default();
    let (mut written, mut failed, mut invalid) = (0usize, 0usize, 0usize);
    let b = bar(logs.len(), "logs abstracted")?;
    for (path, log) in &logs {
        b.inc(1);
        let stem = path.file_stem().unwrap_or_default().to_string_lossy();
        let out = match abstract_session(log, &cal, &params) {
            Ok(o) => o,
            Err(e) => {
                tracing::warn!("{}: {e}", path.display());
                failed += 1;
                continue;
            }
        };
        let problems = record::validate(&out.session);
        if !problems.is_empty() {
            invalid += 1;
            tracing::warn!(
                "{}: {} record problem(s), first: {}",
                path.display(),
                problems.len(),
                problems[0]
            );
        }
        let dest = a.out.join(format!("{stem}.jsonl"));
        record::write_session_file(&dest, &out.session)
            .with_context(|| format!("writing {}", dest.display()))?;
        written += 1;
        if let Some(dir) = &a.compare_with {
            let tp = dir.join(format!("{stem}.jsonl"));
            match record::read_session(&tp) {
                Ok(truth) => report.add(&out, &truth, 1.0, 3.0),
                Err(e) => tracing::warn!("no truth for {}: {e}", path.display()),
            }
        }
    }
    b.finish_and_clear();
    println!(
        "{written} records written to {} ({failed} logs failed, {invalid} records invalid)",
        a.out.display()
    );
    if a.compare_with.is_some() {
        print_report(&report);
    }
    Ok(if failed + invalid == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn pct(x: Option<f64>) -> String {
    x.map_or_else(|| "n/a".into(), |v| format!("{:.1} %", 100.0 * v))
}

fn print_report(r: &AbstractionReport) {
    println!(
        "compared with the simulator's records of {} sessions",
        r.sessions
    );
    println!(
        "motion target right within 3 s of the move's start: {} ({} of {} customer moves)",
        pct(r.target_hit_rate()),
        r.move_hits,
        r.moves
    );
    println!(
        "formation of matched actions: {} ({} of {})",
        pct(r.formation.accuracy()),
        r.formation.correct,
        r.formation.total
    );
    println!(
        "actions (same actor, within 1 s): precision {} ({} of {} produced), recall {} ({} of {} true)",
        pct(r.precision()),
        r.matched,
        r.produced,
        pct(r.recall()),
        r.matched,
        r.truth
    );
    let kinds = ["present_object", "face_to_face", "waiting", "none"];
    println!("formation confusion (rows: truth, columns: produced)");
    println!("{:<16}{}", "", kinds.map(|k| format!("{k:>15}")).concat());
    for (k, row) in kinds.iter().zip(&r.formation.confusion) {
        println!("{k:<16}{}", row.map(|n| format!("{n:>15}")).concat());
    }
    println!("{:<18} {:>9} {:>7}", "field", "agreement", "n");
    for (name, f) in r.table() {
        println!("{name:<18} {:>9} {:>7}", pct(f.share()), f.total);
    }
}
