//! `hri router`: a Zenoh router for a site or the demo, open or secured
//! by a config (`configs/secure/router.json5`).

use std::process::ExitCode;

use anyhow::{Context, Result};

/// `hri router`: relays until Ctrl-C.
pub fn run_router(listen: &[String], config: Option<std::path::PathBuf>) -> Result<ExitCode> {
    let mut endpoints = hri_shared::config::ZenohEndpoints::listening(listen);
    if listen.is_empty() && config.is_none() {
        endpoints.listen = vec!["tcp/127.0.0.1:7448".to_owned()];
    }
    let secured = config
        .as_ref()
        .map(|c| format!(" (config {})", c.display()));
    endpoints.config = config;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    rt.block_on(async {
        let r = hri_net::open_router_with(&endpoints).await?;
        let listening = match endpoints.listen.is_empty() {
            true => "the config's endpoints".to_owned(),
            false => endpoints.listen.join(", "),
        };
        println!(
            "hri router: listening on {listening}{}",
            secured.unwrap_or_default()
        );
        tokio::signal::ctrl_c().await?;
        let _ = r.close().await;
        Ok(ExitCode::SUCCESS)
    })
}
