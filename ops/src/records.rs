//! `hri records validate|stats`: the first look at a folder of records.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use clap::Subcommand;
use hri_shared::config::Catalog;
use hri_shared::record::{self, Actor, Meaning, RecordError, RecordStats, Session};
use hri_sim::Interpreter;
use hri_sim::same_meaning;
use serde_json::{Value, json};

#[derive(Subcommand)]
pub enum RecordsCommand {
    /// Validate record files (files, or folders searched for *.jsonl); exit
    /// 1 and list every problem if any is invalid.
    Validate {
        /// Record files or folders; `-` reads one record from stdin.
        #[arg(required = true)]
        paths: Vec<PathBuf>,
    },
    /// Print sessions, actions per actor, utterances, words per utterance,
    /// distinct utterances and vocabulary (also at 2,500 and 10,000
    /// utterances), the mean clerk-clerk gap, formations and landmarks
    /// visited; on records with truth, the recognizer's word and utterance
    /// accuracy and sentence-level ASR correctness (the simulator's coder
    /// reads the recognized text; its meaning must be the true one).
    Stats {
        /// Record files or folders; `-` reads one record from stdin.
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// The catalog the coder knows products and features from; without
        /// the file, sentence-level correctness is not judged.
        #[arg(long, env = "HRI_CATALOG", default_value = "configs/catalog.toml")]
        catalog: PathBuf,
    },
}

pub fn run(cmd: RecordsCommand) -> Result<ExitCode> {
    match cmd {
        RecordsCommand::Validate { paths } => validate(&paths),
        RecordsCommand::Stats { paths, catalog } => stats(&paths, &catalog),
    }
}

/// [`record::read_sessions`], where `-` is one record read from stdin.
fn read(paths: &[PathBuf]) -> Result<Vec<record::FileRead>> {
    let mut out = Vec::new();
    for p in paths {
        if p.as_os_str() == "-" {
            let mut text = String::new();
            std::io::Read::read_to_string(&mut std::io::stdin(), &mut text)?;
            let r = record::parse_session(&text).map_err(|problems| RecordError::Invalid {
                path: p.clone(),
                problems,
            });
            out.push((p.clone(), r));
        } else {
            out.extend(record::read_sessions(std::slice::from_ref(p))?);
        }
    }
    Ok(out)
}

fn validate(paths: &[PathBuf]) -> Result<ExitCode> {
    let results = read(paths)?;
    if results.is_empty() {
        anyhow::bail!("no record files (*.jsonl) found in {}", show(paths));
    }
    let mut bad = 0;
    let mut invalid = Vec::new();
    for (path, r) in &results {
        if let Err(e) = r {
            bad += 1;
            say!("{e}");
            let problems: Vec<Value> = e
                .problems()
                .iter()
                .map(|p| json!({"line": p.line, "field": p.field, "message": p.message}))
                .collect();
            invalid.push(json!({"file": path, "error": e.to_string(), "problems": problems}));
        }
    }
    say!(
        "{} file(s) checked, {} valid, {bad} invalid",
        results.len(),
        results.len() - bad
    );
    if crate::output::json() {
        crate::output::print_json(
            "hri.cli.records-validate/1",
            &json!({
                "files": results.len(),
                "valid": results.len() - bad,
                "invalid": invalid,
            }),
        );
    }
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn stats(paths: &[PathBuf], catalog: &Path) -> Result<ExitCode> {
    let results = read(paths)?;
    let catalog = &crate::configs::resolve(catalog)?;
    let coder = if catalog.exists() {
        Some(Interpreter::new(&Catalog::load(catalog)?))
    } else {
        eprintln!(
            "{}: no catalog, sentence-level ASR correctness not judged",
            catalog.display()
        );
        None
    };
    let mut st = RecordStats::default();
    let mut bad = 0;
    for (_, r) in &results {
        match r {
            Ok(s) => {
                st.add(s);
                if let Some(coder) = &coder {
                    judge_speech(coder, s, &mut st);
                }
            }
            Err(e) => {
                bad += 1;
                eprintln!("skipped: {e}");
            }
        }
    }
    if crate::output::json() {
        crate::output::print_json("hri.cli.records-stats/1", &stats_json(&st, bad));
    } else {
        print!("{}", st.table());
    }
    if bad > 0 {
        say!("({bad} invalid file(s) skipped; run `hri records validate` for details)");
    }
    Ok(ExitCode::SUCCESS)
}

/// Has the coder judge every recognized utterance with a true meaning.
fn judge_speech(coder: &Interpreter, s: &Session, st: &mut RecordStats) {
    for a in &s.actions {
        let (Some(sp), Some(t)) = (&a.speech, &a.truth) else {
            continue;
        };
        let Some(intent) = &t.intent else { continue };
        let truth = Meaning {
            intent: intent.clone(),
            topic: t.topic.clone(),
            product: t.product.clone(),
        };
        let said = if a.actor == Actor::Customer {
            coder.interpret_customer(&sp.text)
        } else {
            coder.interpret(&sp.text)
        };
        st.add_understood(a.actor, said.is_some_and(|m| same_meaning(&m, &truth)));
    }
}

fn show(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The figures of `hri records stats` as one JSON object (docs/commands.md).
fn stats_json(st: &RecordStats, invalid: usize) -> Value {
    let actors: serde_json::Map<String, Value> = [Actor::Customer, Actor::Shopkeeper, Actor::Robot]
        .into_iter()
        .filter(|a| st.actions.get(a).copied().unwrap_or(0) > 0 || st.texts.contains_key(a))
        .map(|a| {
            let vocabulary_at: serde_json::Map<String, Value> = record::VOCABULARY_AT
                .iter()
                .map(|&n| (n.to_string(), json!(st.vocabulary(a, Some(n)))))
                .collect();
            let asr = st.asr.get(&a).map(|c| {
                json!({
                    "word_accuracy": c.word_accuracy(),
                    "utterance_accuracy": c.utterance_accuracy(),
                    "sentence_correctness": c.sentence_correctness(),
                    "utterances": c.utterances,
                })
            });
            let v = json!({
                "actions": st.actions.get(&a).copied().unwrap_or(0),
                "utterances": st.utterances.get(&a).copied().unwrap_or(0),
                "words_per_utterance": st.words_per_utterance(a),
                "distinct_share": st.distinct_share(a),
                "vocabulary": st.vocabulary(a, None),
                "vocabulary_at": vocabulary_at,
                "asr": asr,
            });
            (a.as_str().to_owned(), v)
        })
        .collect();
    json!({
        "sessions": st.sessions,
        "invalid_files": invalid,
        "mean_duration_secs": if st.sessions == 0 { 0.0 } else { st.seconds / st.sessions as f64 },
        "actions": st.total_actions(),
        "mean_clerk_gap_secs": st.mean_clerk_gap(),
        "clerk_gaps": st.clerk_gaps.len(),
        "by_actor": actors,
        "formations": st.formations.iter().map(|(k, n)| (k.as_str().to_owned(), json!(n))).collect::<serde_json::Map<_, _>>(),
        "customer_visits": st.customer_visits,
    })
}
