//! Where `hri` finds its configuration when a default path is used. The
//! defaults name files under `configs/` as the checkout has them; run from
//! anywhere else, `hri` uses the folder `$HRI_CONFIGS`, else the built-in
//! copy of the checkout's configs (compiled into the binary), written once
//! under `$XDG_DATA_HOME/hri/configs` (`~/.local/share/hri/configs`) so
//! the files keep their relative references (a store file names
//! `../catalog.toml`) and an operator can read and edit them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

macro_rules! built_in {
    ($($rel:literal),* $(,)?) => {
        &[$(($rel, include_str!(concat!("../../configs/", $rel)))),*]
    };
}

/// The checkout's `configs/` folder, file by file.
const BUILT_IN: &[(&str, &str)] = built_in!(
    "catalog.toml",
    "fleet.toml",
    "stores/store-a.toml",
    "stores/store-b.toml",
    "stores/store-c.toml",
    "calibration/store-a.json",
    "calibration/store-b.json",
    "calibration/store-c.json",
    "zenoh/edge.json5",
    "zenoh/learner.json5",
    "zenoh/router.json5",
    "deictic/fig-4-4.json",
);

/// The folder `configs/...` paths mean when `./configs` is not there.
fn home() -> Result<PathBuf> {
    if let Some(d) = std::env::var_os("HRI_CONFIGS") {
        return Ok(PathBuf::from(d));
    }
    let data = std::env::var_os("XDG_DATA_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/share")))
        .context(
            "neither HRI_CONFIGS, XDG_DATA_HOME nor HOME is set: no place for the built-in configs",
        )?;
    let dir = data.join("hri/configs");
    for (rel, text) in BUILT_IN {
        let p = dir.join(rel);
        if !p.exists() {
            if let Some(parent) = p.parent() {
                std::fs::create_dir_all(parent)
                    .with_context(|| format!("creating {}", parent.display()))?;
            }
            std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
        }
    }
    Ok(dir)
}

/// `path` itself when it exists or is not under `configs/`; else the same
/// file in `$HRI_CONFIGS` or the built-in configs.
pub fn resolve(path: &Path) -> Result<PathBuf> {
    if path.exists() {
        return Ok(path.to_owned());
    }
    match path.strip_prefix("configs") {
        Ok(rel) => Ok(home()?.join(rel)),
        Err(_) => Ok(path.to_owned()),
    }
}
