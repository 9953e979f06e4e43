//! Where a session's file lives below `data_dir/sessions`, and the walk
//! that finds every file again when the index must be rebuilt.
//!
//! `<store>/<robot>/<session chunk>/.../<last chunk>.jsonl`: the session
//! id's own `/`-separated chunks become folders, so no file name grows past
//! the file system's limit and a folder listing reads like the ids.

use std::io;
use std::path::{Component, Path, PathBuf};

use hri_shared::durable;

const EXT: &str = ".jsonl";

/// The file of a session, relative to the sessions folder; `Err` says why
/// the ids cannot name a file (the record is then rejected, not stored).
pub fn relative_path(store: &str, robot: &str, session: &str) -> Result<PathBuf, String> {
    let mut p = PathBuf::new();
    let chunks: Vec<&str> = session.split('/').collect();
    for (what, chunk) in [("store", store), ("robot", robot)]
        .into_iter()
        .chain(chunks.iter().map(|c| ("session", *c)))
    {
        if chunk.is_empty() || chunk == "." || chunk == ".." || chunk.contains(['/', '\\']) {
            return Err(format!("{what} id part {chunk:?} cannot name a file"));
        }
        // A chunk named like a record file or a temporary one could collide
        // with another session's file.
        if chunk.ends_with(EXT) || durable::is_tmp(Path::new(chunk)) {
            return Err(format!(
                "{what} id part {chunk:?} ends with {EXT:?} or {:?}, which the store reserves",
                durable::TMP_SUFFIX
            ));
        }
        p.push(chunk);
    }
    let mut name = p.file_name().unwrap_or_default().to_owned();
    name.push(EXT);
    p.set_file_name(name);
    Ok(p)
}

/// The (store, robot, session) a relative path names, or `None` for a file
/// that is not a session file of this layout.
pub fn parse_relative(rel: &Path) -> Option<(String, String, String)> {
    let mut parts = Vec::new();
    for c in rel.components() {
        match c {
            Component::Normal(s) => parts.push(s.to_str()?.to_owned()),
            _ => return None,
        }
    }
    if parts.len() < 3 {
        return None;
    }
    let last = parts.pop()?;
    parts.push(last.strip_suffix(EXT)?.to_owned());
    let store = parts.remove(0);
    let robot = parts.remove(0);
    Some((store, robot, parts.join("/")))
}

/// Every session file (relative paths, sorted) and every leftover
/// temporary file (absolute) below `root`.
pub fn scan(root: &Path) -> io::Result<(Vec<PathBuf>, Vec<PathBuf>)> {
    let mut files = Vec::new();
    let mut tmps = Vec::new();
    if root.is_dir() {
        walk(root, root, &mut files, &mut tmps)?;
    }
    files.sort();
    Ok((files, tmps))
}

fn walk(
    root: &Path,
    dir: &Path,
    files: &mut Vec<PathBuf>,
    tmps: &mut Vec<PathBuf>,
) -> io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let path = entry.path();
        if entry.file_type()?.is_dir() {
            walk(root, &path, files, tmps)?;
        } else if durable::is_tmp(&path) {
            tmps.push(path);
        } else if path.to_str().is_some_and(|p| p.ends_with(EXT))
            && let Ok(rel) = path.strip_prefix(root)
        {
            files.push(rel.to_owned());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip_and_refuse_tricks() {
        let p = relative_path("store-a", "r1", "store-a/20261213/0007").unwrap();
        assert_eq!(p, Path::new("store-a/r1/store-a/20261213/0007.jsonl"));
        assert_eq!(
            parse_relative(&p).unwrap(),
            (
                "store-a".into(),
                "r1".into(),
                "store-a/20261213/0007".into()
            )
        );
        assert_eq!(
            parse_relative(&relative_path("s", "r", "x.1").unwrap()).unwrap(),
            ("s".into(), "r".into(), "x.1".into())
        );
        for bad in ["..", "a/../b", "a/.", "b.jsonl/c", "a.tmp"] {
            assert!(relative_path("s", "r", bad).is_err(), "{bad}");
        }
        assert!(parse_relative(Path::new("s/r.jsonl")).is_none());
        assert!(parse_relative(Path::new("s/r/x.txt")).is_none());
    }
}
