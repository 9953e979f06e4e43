//! What the demo tells at its end: the table per shop, the history of
//! the learner's runs with each gate decision, its plot, and the same as
//! JSON; read back from the demo's folder, so it shows what was stored.

use std::path::{Path, PathBuf};

use hri_sim::Measures;

/// One shop's line of the closing table.
pub(super) struct Row {
    pub(super) store: String,
    pub(super) name: String,
    pub(super) collected: usize,
    pub(super) version: String,
    pub(super) robot: Measures,
    pub(super) uploaded: usize,
}

/// One line of run history: what was trained, compared and decided.
fn run_line(r: &hri_fleet::train::RunRecord) -> String {
    let score = |s: &Option<hri_fleet::gate::Score>| {
        s.as_ref().map_or("-".to_owned(), |s| {
            format!("{:.1} % ({}/{})", 100.0 * s.agreement, s.agreeing, s.points)
        })
    };
    let test = r
        .gate
        .as_ref()
        .and_then(|g| g.test)
        .map_or("-".to_owned(), |t| {
            format!("b={} c={} p={:.3}", t.b, t.c, t.p_value)
        });
    let decision = if r.promoted {
        format!("promoted {}", r.version.as_deref().unwrap_or("?"))
    } else {
        "kept production".to_owned()
    };
    format!(
        "| {} | {} | {} | {} | {} | {test} | {decision} | {} |",
        r.id,
        r.data.train_sessions,
        r.data.held_out,
        score(&r.candidate),
        score(&r.production),
        r.reason.replace('|', "/"),
    )
}

/// The run history under the table in `summary.md`.
pub(super) fn history(out: &Path) -> String {
    let mut t = String::from(
        "\n## Training runs and gate decisions\n\nAgreement with the human clerk on held-out sessions neither model trained on (a proxy for behaviour correctness; `docs/config.md`); McNemar over the paired points: b = only the candidate agrees, c = only production.\n\n| run | trained on | held out | candidate | production | McNemar | decision | reason |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in hri_fleet::train::read_records(&out.join("fleet")) {
        t.push_str(&run_line(&r));
        t.push('\n');
    }
    t
}

/// The gate's history as a plot: each run's candidate and the production
/// model it was compared with, on the same held-out points, so a reader
/// sees at a glance whether retraining helps as the data grow.
pub(super) fn runs_chart(out: &Path) -> Option<String> {
    let runs = hri_fleet::train::read_records(&out.join("fleet"));
    if runs.is_empty() {
        return None;
    }
    let points = |pick: fn(&hri_fleet::train::RunRecord) -> Option<&hri_fleet::gate::Score>| {
        runs.iter()
            .enumerate()
            .filter_map(|(i, r)| pick(r).map(|s| ((i + 1) as f64, 100.0 * s.agreement)))
            .collect::<Vec<_>>()
    };
    let mut chart = crate::svg::LineChart::new(
        "Gate decisions: agreement with the human clerk on held-out sessions",
        "training run",
        "agreement (%)",
    );
    chart.series = vec![
        crate::svg::Series::new("candidate", points(|r| r.candidate.as_ref())),
        crate::svg::Series::new("production", points(|r| r.production.as_ref())),
    ];
    Some(chart.to_svg())
}

/// Bytes under `dir`, recursively.
pub(super) fn size_of(dir: &Path) -> u64 {
    std::fs::read_dir(dir).map_or(0, |rd| {
        rd.flatten()
            .map(|e| match e.metadata() {
                Ok(m) if m.is_dir() => size_of(&e.path()),
                Ok(m) => m.len(),
                Err(_) => 0,
            })
            .sum()
    })
}

pub(super) fn table(rows: &[Row]) -> String {
    let mut t = String::from(
        "| shop | layout | human sessions collected | model | robot sessions uploaded | behaviour correctness | proactivity | ASR correctness |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        t.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.1} % ({}/{}) | {} | {:.1} % |\n",
            r.store,
            r.name,
            r.collected,
            r.version,
            r.uploaded,
            100.0 * r.robot.behaviour_correctness(),
            r.robot.customer_ok + r.robot.yields_ok,
            r.robot.customer_actions + r.robot.yields,
            if r.robot.yields == 0 {
                "– (no yields)".to_owned()
            } else {
                format!(
                    "{:.1} % ({}/{})",
                    100.0 * r.robot.proactivity(),
                    r.robot.yields_ok,
                    r.robot.yields
                )
            },
            100.0 * r.robot.asr_correctness(),
        ));
    }
    t
}

/// A finished visit log under `dir` (the first in path order), to name in
/// the closing line.
pub(super) fn first_visit_log(dir: &Path) -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).ok()?.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "mcap") {
                found.push(p);
            }
        }
    }
    found.into_iter().min()
}

/// The demo's tables as one JSON document: a row per shop, the runs.
pub(super) fn summary_json(rows: &[Row], out: &Path) -> serde_json::Value {
    let shops: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "store": r.store,
                "layout": r.name,
                "human_sessions_collected": r.collected,
                "model": r.version,
                "robot_sessions_uploaded": r.uploaded,
                "behaviour_correctness": r.robot.behaviour_correctness(),
                "judged": r.robot.customer_actions + r.robot.yields,
                "proactivity": (r.robot.yields > 0).then(|| r.robot.proactivity()),
                "yields": r.robot.yields,
                "asr_correctness": r.robot.asr_correctness(),
            })
        })
        .collect();
    let runs: Vec<serde_json::Value> = hri_fleet::train::read_records(&out.join("fleet"))
        .iter()
        .map(|r| {
            serde_json::json!({
                "id": r.id,
                "sessions": r.data.train_sessions,
                "candidate": r.candidate,
                "production": r.production,
                "promoted": r.promoted,
                "version": r.version,
                "reason": r.reason,
            })
        })
        .collect();
    serde_json::json!({"out": out, "shops": shops, "runs": runs})
}
