//! `hri keys`: makes the learner's signing key pair. The secret stays with
//! the learner (`signing_key` in its fleet config); the public file is
//! copied to every edge (`learner_keys` in the store file's `[edge]`
//! table), which then installs only what this key signed.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Subcommand;
use hri_shared::signing::Signer;

#[derive(Subcommand)]
pub enum KeysCommand {
    /// A new learner key pair: `<out>/<name>.key` (secret, mode 0600) and
    /// `<out>/<name>.pub`. Refuses to overwrite either file.
    NewLearner {
        #[arg(long, default_value = "var/keys")]
        out: PathBuf,
        #[arg(long, default_value = "learner")]
        name: String,
    },
}

pub fn run(c: KeysCommand) -> Result<ExitCode> {
    match c {
        KeysCommand::NewLearner { out, name } => {
            let s = Signer::generate()?;
            let (secret, public) = s.write_pair(&out, &name)?;
            println!(
                "learner key {}: secret {} (keep it on the learner), public {} (pin it on every edge)",
                s.public(),
                secret.display(),
                public.display()
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}
