//! `hri records validate|stats`: the first look at a folder of records.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Subcommand;
use hri_shared::record::{self, RecordStats};

#[derive(Subcommand)]
pub enum RecordsCommand {
    /// Validate record files (files, or folders searched for *.jsonl); exit
    /// 1 and list every problem if any is invalid.
    Validate {
        #[arg(required = true)]
        paths: Vec<PathBuf>,
    },
    /// Print sessions, actions per actor, utterances, words per utterance,
    /// the mean clerk-clerk gap, formations and landmarks visited.
    Stats {
        #[arg(required = true)]
        paths: Vec<PathBuf>,
    },
}

pub fn run(cmd: RecordsCommand) -> Result<ExitCode> {
    match cmd {
        RecordsCommand::Validate { paths } => validate(&paths),
        RecordsCommand::Stats { paths } => stats(&paths),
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

fn stats(paths: &[PathBuf]) -> Result<ExitCode> {
    let results = record::read_sessions(paths)?;
    let mut st = RecordStats::default();
    let mut bad = 0;
    for (_, r) in &results {
        match r {
            Ok(s) => st.add(s),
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

fn show(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
