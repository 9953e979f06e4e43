//! `hri fleet runs [--compare A B]`: the learner's training runs from
//! their run records (`<data_dir>/runs/*.json`, docs/config.md), with the
//! data each saw (session count and a hash of the session set, the same
//! hash the promoted bundle's manifest carries), its parameters, scores
//! and the gate's decision. Read from the files, so it works while the
//! learner runs.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use hri_fleet::train::{RunRecord, read_records};
use hri_shared::bundle::session_set_sha256;
use serde_json::{Value, json};

use crate::output::{InputError, json as json_output, print_json};

/// One run as `hri fleet runs` shows it.
fn summary(r: &RunRecord, data_dir: &Path) -> Value {
    let trained_on = r.data.trained_on.as_deref();
    json!({
        "id": r.id,
        "trigger": r.trigger,
        "started_at": r.started_at,
        "duration_secs": r.duration_secs,
        "sessions": r.data.train_sessions,
        "held_out": r.data.held_out,
        "stores": r.data.stores,
        // Format-1 records do not list their sessions: no hash.
        "data_sha256": trained_on.map(session_set_sha256),
        "parameters": r.parameters,
        "candidate": r.candidate,
        "production": r.production,
        "p_value": r.gate.as_ref().and_then(|g| g.test.as_ref()).map(|t| t.p_value),
        "promoted": r.promoted,
        "version": r.version,
        "reason": r.reason,
        "curves": curves(data_dir, &r.id),
    })
}

/// Plots written beside the run record (`runs/<id>-*.svg`): the learner's
/// training curve (`<id>-training.svg`) and any an operator put there.
fn curves(data_dir: &Path, id: &str) -> Vec<PathBuf> {
    let prefix = format!("{id}-");
    let Ok(rd) = std::fs::read_dir(data_dir.join("runs")) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.extension().is_some_and(|x| x == "svg")
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with(&prefix))
        })
        .collect();
    v.sort();
    v
}

/// Lists every run, oldest first, or compares two side by side.
pub fn run(data_dir: &Path, compare: Option<&[String]>) -> Result<ExitCode> {
    let runs = read_records(data_dir);
    match compare {
        Some([a, b]) => {
            let find = |id: &str| {
                runs.iter().find(|r| r.id == id).ok_or_else(|| {
                    InputError(format!(
                        "no run {id:?} in {}; runs: {}",
                        data_dir.join("runs").display(),
                        runs.iter()
                            .map(|r| r.id.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                })
            };
            let (ra, rb) = (find(a)?, find(b)?);
            compare_two(ra, rb, data_dir);
        }
        Some(_) => return Err(InputError("--compare takes two run ids".into()).into()),
        None => list(&runs, data_dir),
    }
    Ok(ExitCode::SUCCESS)
}

fn list(runs: &[RunRecord], data_dir: &Path) {
    if json_output() {
        let v: Vec<Value> = runs.iter().map(|r| summary(r, data_dir)).collect();
        print_json("hri.cli.fleet-runs/1", &json!({ "runs": v }));
        return;
    }
    println!(
        "{:<10} {:<16} {:<9} {:>8} {:<12} {:<9} {:>9} {:>10} {:>6} {:>7}  decision",
        "run",
        "started (UTC)",
        "trigger",
        "sessions",
        "data",
        "predictor",
        "candidate",
        "production",
        "points",
        "p"
    );
    for r in runs {
        let s = summary(r, data_dir);
        let pct = |v: &Value| {
            v.get("agreement")
                .and_then(Value::as_f64)
                .map_or("-".to_owned(), |a| format!("{:.1} %", 100.0 * a))
        };
        println!(
            "{:<10} {:<16} {:<9} {:>8} {:<12} {:<9} {:>9} {:>10} {:>6} {:>7}  {}",
            r.id,
            utc(r.started_at),
            s["trigger"].as_str().unwrap_or("-"),
            r.data.train_sessions,
            s["data_sha256"]
                .as_str()
                .map_or("-", |h| &h[..12.min(h.len())]),
            r.parameters.predictor,
            pct(&s["candidate"]),
            pct(&s["production"]),
            r.candidate.as_ref().map_or(0, |c| c.points),
            s["p_value"]
                .as_f64()
                .map_or("-".to_owned(), |p| format!("{p:.3}")),
            match &r.version {
                Some(v) if r.promoted => format!("promoted {v}"),
                _ => format!("kept production ({})", r.reason),
            }
        );
        for c in curves(data_dir, &r.id) {
            println!("{:<10} curve {}", "", c.display());
        }
    }
    println!(
        "{} run(s) in {}",
        runs.len(),
        data_dir.join("runs").display()
    );
}

/// Every leaf of a JSON value as (dotted path, value), in order.
fn leaves(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(&p, x, out);
            }
        }
        _ => out.push((prefix.to_owned(), v.clone())),
    }
}

fn compare_two(a: &RunRecord, b: &RunRecord, data_dir: &Path) {
    let (sa, sb) = (summary(a, data_dir), summary(b, data_dir));
    let set = |r: &RunRecord| -> std::collections::BTreeSet<String> {
        r.data.trained_on.iter().flatten().cloned().collect()
    };
    let (ta, tb) = (set(a), set(b));
    let data = json!({
        "same_sessions": sa["data_sha256"] == sb["data_sha256"] && !sa["data_sha256"].is_null(),
        "only_in_a": ta.difference(&tb).count(),
        "only_in_b": tb.difference(&ta).count(),
        "in_both": ta.intersection(&tb).count(),
    });
    let (mut la, mut lb) = (Vec::new(), Vec::new());
    // Everything but the free text and the file lists, leaf by leaf.
    let strip = |mut s: Value| {
        if let Some(m) = s.as_object_mut() {
            m.remove("curves");
            m.remove("reason");
        }
        s
    };
    leaves("", &strip(sa.clone()), &mut la);
    leaves("", &strip(sb.clone()), &mut lb);
    let mut rows: Vec<(String, Value, Value)> = Vec::new();
    for (k, va) in &la {
        let vb = lb
            .iter()
            .find(|(kb, _)| kb == k)
            .map_or(Value::Null, |x| x.1.clone());
        rows.push((k.clone(), va.clone(), vb));
    }
    for (k, vb) in &lb {
        if !la.iter().any(|(ka, _)| ka == k) {
            rows.push((k.clone(), Value::Null, vb.clone()));
        }
    }
    if json_output() {
        let differ: Vec<&str> = rows
            .iter()
            .filter(|r| r.1 != r.2)
            .map(|r| r.0.as_str())
            .collect();
        print_json(
            "hri.cli.fleet-runs-compare/1",
            &json!({"a": sa, "b": sb, "data": data, "differ": differ}),
        );
        return;
    }
    let show = |v: &Value| match v {
        Value::Null => "-".to_owned(),
        Value::String(s) => s.clone(),
        Value::Number(n) if n.as_f64().is_some_and(|f| f.fract() != 0.0) => {
            format!("{:.4}", n.as_f64().unwrap_or(0.0))
        }
        other => other.to_string(),
    };
    println!("{:<40} {:<28} {:<28}", "", a.id, b.id);
    for (k, va, vb) in &rows {
        if k.ends_with("trained_on") {
            continue;
        }
        let mark = if va != vb { "*" } else { " " };
        let cut = |s: String| {
            if s.chars().count() > 27 {
                format!("{}…", s.chars().take(26).collect::<String>())
            } else {
                s
            }
        };
        println!("{mark}{k:<39} {:<28} {:<28}", cut(show(va)), cut(show(vb)));
    }
    println!(
        "sessions: {} in both, {} only in {}, {} only in {}{}",
        data["in_both"],
        data["only_in_a"],
        a.id,
        data["only_in_b"],
        b.id,
        if data["same_sessions"] == true {
            " (the same session set)"
        } else {
            ""
        }
    );
    println!("{}: {}", a.id, a.reason);
    println!("{}: {}", b.id, b.reason);
    println!("(* marks what differs)");
}

/// Seconds since the epoch as `YYYY-MM-DD HH:MM` (UTC).
fn utc(t: f64) -> String {
    let secs = t.max(0.0) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_dates() {
        assert_eq!(super::utc(0.0), "1970-01-01 00:00");
        assert_eq!(super::utc(951_782_400.0), "2000-02-29 00:00");
        assert_eq!(super::utc(1_796_000_000.0), "2026-11-30 00:53");
    }
}
