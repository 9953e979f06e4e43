//! `hri keys`: makes the learner's signing key pair, and the Zenoh
//! identities of a secured fleet (`crate::site`). The secret stays with
//! the learner (`signing_key` in its fleet config); the public file is
//! copied to every edge (`learner_keys` in the store file's `[edge]`
//! table), which then installs only what this key signed.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Subcommand;
use hri_shared::signing::Signer;

// The variants are the command names (`hri keys new-learner|new-fleet|new-site`).
#[allow(clippy::enum_variant_names)]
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
    /// A whole secured fleet's identities in `--out`: `users.txt` and
    /// `router.json5` (the site router: user/password and access control),
    /// `learner.json5`, `operator.json5` and `<store>.json5` per store,
    /// each with a fresh password (`docs/security.md`).
    NewFleet {
        /// Store ids, comma-separated.
        #[arg(long, value_delimiter = ',', required = true)]
        stores: Vec<String>,
        #[arg(long, default_value = "var/secure")]
        out: PathBuf,
        /// Where the router listens and everyone connects; `tls/` (the
        /// default) also makes the fleet's CA and a certificate per
        /// identity (mutual TLS), `tcp/` user/password only.
        #[arg(long, default_value = "tls/127.0.0.1:7448")]
        router: String,
        #[arg(long, default_value = "hri")]
        prefix: String,
    },
    /// One new shop's identity: `<out>/<store>.json5` with a fresh
    /// password (and with a `tls/` router, the shop's certificate signed
    /// by the fleet CA), and the lines to add to the router's files.
    NewSite {
        store: String,
        #[arg(long, default_value = "var/secure")]
        out: PathBuf,
        #[arg(long, default_value = "tls/127.0.0.1:7448")]
        router: String,
        /// The folder of the fleet CA (`ca.cert.pem`, `ca.key.pem`); `--out` by default.
        #[arg(long)]
        ca: Option<PathBuf>,
        #[arg(long, default_value = "hri")]
        prefix: String,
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
        KeysCommand::NewFleet {
            stores,
            out,
            router,
            prefix,
        } => {
            let stores: Vec<&str> = stores.iter().map(String::as_str).collect();
            let f = crate::site::write_fleet(&out, &prefix, &stores, &router)?;
            println!(
                "router {} (with users.txt), learner {}, operator {}",
                f.router.display(),
                f.learner.display(),
                f.operator.display()
            );
            if let Some(ca) = &f.ca {
                println!(
                    "fleet CA {} (its key ca.key.pem beside it issues new sites: keep it off the shops)",
                    ca.display()
                );
            }
            for (s, p) in &f.stores {
                println!("{s}: {}", p.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        KeysCommand::NewSite {
            store,
            out,
            router,
            ca,
            prefix,
        } => {
            let ca = ca.unwrap_or_else(|| out.clone());
            print!(
                "{}",
                crate::site::new_site(&out, &prefix, &store, &router, &ca)?
            );
            Ok(ExitCode::SUCCESS)
        }
    }
}
