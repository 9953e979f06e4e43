//! `hri records validate|stats`: the first look at a folder of records.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use clap::Subcommand;
use hri_shared::config::Catalog;
use hri_shared::record::{self, Actor, Meaning, RecordStats, Session};
use hri_sim::Interpreter;
use hri_sim::interpret::same_meaning;

#[derive(Subcommand)]
pub enum RecordsCommand {
    /// Validate record files (files, or folders searched for *.jsonl); exit
    /// 1 and list every problem if any is invalid.
    Validate {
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
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// The catalog the coder knows products and features from; without
        /// the file, sentence-level correctness is not judged.
        #[arg(long, default_value = "configs/catalog.toml")]
        catalog: PathBuf,
    },
}

pub fn run(cmd: RecordsCommand) -> Result<ExitCode> {
    match cmd {
        RecordsCommand::Validate { paths } => validate(&paths),
        RecordsCommand::Stats { paths, catalog } => stats(&paths, &catalog),
    }
}

fn validate(paths: &[PathBuf]) -> Result<ExitCode> {
    let results = record::read_sessions(paths)?;
    if results.is_empty() {
        anyhow::bail!("no record files (*.jsonl) found in {}", show(paths));
    }
    let mut bad = 0;
    for (_, r) in &results {
        if let Err(e) = r {
            bad += 1;
            println!("{e}");
        }
    }
    println!(
        "{} file(s) checked, {} valid, {bad} invalid",
        results.len(),
        results.len() - bad
    );
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn stats(paths: &[PathBuf], catalog: &Path) -> Result<ExitCode> {
    let results = record::read_sessions(paths)?;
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
    print!("{}", st.table());
    if bad > 0 {
        println!("({bad} invalid file(s) skipped; run `hri records validate` for details)");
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
