//! `hri train`: fit a model bundle from session records.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use hri_policies::predict::{Model, Runtime, fit};

use crate::learn::{FitArgs, FitProgress, catalog_vocabulary, load_sessions};

#[derive(Args)]
pub struct TrainArgs {
    /// Folders or files of session records.
    #[arg(long, required = true, num_args = 1..)]
    sessions: Vec<PathBuf>,
    /// The bundle to write; `-` writes it to stdout.
    #[arg(long)]
    out: PathBuf,
    /// Also train on human-robot sessions.
    #[arg(long)]
    include_robot: bool,
    /// The catalog whose product and feature names a spoken wording is
    /// checked against (a likely misrecognition of one is never said).
    #[arg(long, env = "HRI_CATALOG", default_value = "configs/catalog.toml")]
    catalog: PathBuf,
    /// How many of the largest speech clusters to list with their wordings.
    #[arg(long, default_value_t = 12)]
    show_clusters: usize,
    #[command(flatten)]
    fit: FitArgs,
}

pub fn run(a: TrainArgs) -> Result<ExitCode> {
    let to_stdout = a.out.as_os_str() == "-";
    if to_stdout && crate::output::json() {
        return Err(crate::output::InputError(
            "--out - and --json both want stdout: write the bundle to a file".into(),
        )
        .into());
    }
    if to_stdout {
        crate::output::take_stdout();
    }
    let mut cfg = a.fit.config()?;
    cfg.vocabulary = catalog_vocabulary(&crate::configs::resolve(&a.catalog)?)?;
    let sessions = load_sessions(&a.sessions, !a.include_robot)?;
    let progress = FitProgress::new(cfg.predictor.as_str());
    let (manifest, bytes) = fit(&sessions, &cfg, &mut |p| progress.update(p))?;
    progress.finish();
    if to_stdout {
        use std::io::Write;
        let mut o = std::io::stdout().lock();
        o.write_all(&bytes)
            .and_then(|()| o.flush())
            .context("writing the bundle to stdout")?;
    } else {
        if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        std::fs::write(&a.out, &bytes).with_context(|| format!("writing {}", a.out.display()))?;
    }
    say!(
        "{}: {} {} from {} sessions ({} decision points, {} classes), {} bytes, sha256 {}",
        a.out.display(),
        manifest.predictor,
        manifest.version,
        manifest.sessions,
        manifest.decision_points,
        manifest.classes,
        bytes.len(),
        &manifest.body_sha256[..16]
    );
    for (k, v) in &manifest.metrics {
        say!("  {k:<18} {v:.4}");
    }
    report_answer(&manifest.metrics);
    let (_, rt) = Runtime::load(&bytes).context("reloading the bundle just written")?;
    report_clusters(rt.model(), a.show_clusters);
    if crate::output::json() {
        let clusters = &rt.model().space.clusters;
        crate::output::print_json(
            "hri.cli.train/1",
            &serde_json::json!({
                "out": a.out,
                "bytes": bytes.len(),
                "manifest": manifest,
                "clusters": clusters.len(),
                "speakable_clusters": clusters.iter().filter(|c| c.speakable).count(),
                "clerk_utterances": clusters.iter().map(|c| c.size).sum::<usize>(),
                "silent_utterances": clusters.iter().filter(|c| !c.speakable).map(|c| c.size).sum::<usize>(),
            }),
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// What the answer model chose and on what evidence, in one line (the
/// `answer_*` metrics; nothing for a predictor without one).
fn report_answer(m: &std::collections::BTreeMap<String, f64>) {
    let get = |k: &str| m.get(k).copied();
    let (Some(nb), Some(ret), Some(points)) = (
        get("answer_bayes_weight"),
        get("answer_retrieval_weight"),
        get("answer_points"),
    ) else {
        return;
    };
    let v = |k: &str| get(k).unwrap_or(f64::NAN);
    let grouping = v("answer_grouping");
    let labels = if grouping < 0.0 {
        format!("one fact across products at cosine {:.1}", -grouping)
    } else if grouping > 1.0 {
        "a label per cluster".to_owned()
    } else {
        format!("clusters joined at meaning cosine {grouping:.1}")
    };
    say!(
        "  answer model: naive Bayes x{nb} (damping {}), retrieval x{ret}, {labels}, repeat x{}; \
         chosen by expected agreement on {points} held-out answers, {:.3} (core alone) -> {:.3} \
         (argmax {:.3} -> {:.3}; log loss {:.2} -> {:.2}; the core alone is calibrated at power {:.2})",
        v("answer_damping"),
        v("answer_repeat"),
        v("answer_expected_before"),
        v("answer_expected_after"),
        v("answer_val_before"),
        v("answer_val_after"),
        v("answer_loss_before"),
        v("answer_loss_after"),
        v("answer_cooled_power"),
    );
}

/// What the clerk's speech turned into: clusters, how much of it is
/// speakable, and the wordings of the largest clusters per context.
fn report_clusters(model: &Model, show: usize) {
    let clusters = &model.space.clusters;
    let speakable = clusters.iter().filter(|c| c.speakable).count();
    let facts = clusters.iter().filter(|c| c.fact).count();
    let total: usize = clusters.iter().map(|c| c.size).sum();
    let silent: usize = clusters
        .iter()
        .filter(|c| !c.speakable)
        .map(|c| c.size)
        .sum();
    let share = |a: usize, b: usize| {
        if b == 0 {
            0.0
        } else {
            100.0 * a as f64 / b as f64
        }
    };
    say!(
        "  speech: {} clusters, {} speakable ({:.1} %), {} facts; clerk speech turned silent {:.1} % ({silent} of {total} utterances)",
        clusters.len(),
        speakable,
        share(speakable, clusters.len()),
        facts,
        share(silent, total),
    );
    let mut order: Vec<usize> = (0..clusters.len()).collect();
    order.sort_by(|&a, &b| clusters[b].size.cmp(&clusters[a].size).then(a.cmp(&b)));
    for &i in order.iter().take(show) {
        let c = &clusters[i];
        say!(
            "  #{i:<4} {:>5} utt  coherence {:.2}{}{}  typical: {}",
            c.size,
            c.coherence,
            if c.speakable { "" } else { "  (silent)" },
            if c.fact { "  fact" } else { "" },
            c.typical
        );
        if let Some(w) = &c.on_customer {
            say!("         answer:      {}", w.text);
        }
        if let Some(w) = &c.on_yield {
            say!("         after yield: {}", w.text);
        }
    }
}
