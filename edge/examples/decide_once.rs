//! What a robot would have done: load a model bundle the way an edge does
//! (hash and golden inputs checked, the net loaded by tract), then run it
//! on every decision point of one recorded visit and print the robot's
//! choice beside what the human clerk did.
//!
//! ```sh
//! cargo run -p hri-ops -- train --sessions DIR --predictor dnn-3-am --out model.hri
//! cargo run -p hri-edge --example decide_once -- model.hri docs/examples/session-record.jsonl
//! ```

use std::path::PathBuf;

use hri_policies::predict::{Runtime, evaluate};
use hri_shared::record::read_session;

fn main() -> anyhow::Result<()> {
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let [model, record] = args.as_slice() else {
        anyhow::bail!("usage: decide_once MODEL.hri RECORD.jsonl");
    };
    let bytes = std::fs::read(model)?;
    // Checks the hash, the body schema and the golden inputs before use.
    let (manifest, runtime) = Runtime::load(&bytes)?;
    println!("model {} ({})", manifest.version, manifest.predictor);
    let session = read_session(record)?;
    for point in evaluate(&runtime, std::slice::from_ref(&session))? {
        let line = &point.line;
        let said = |text: Option<&String>| text.map_or("(silent)".to_owned(), |t| format!("{t:?}"));
        let robot = match &line.predicted {
            None => "nothing".to_owned(),
            Some(p) => format!("{} -> {:?}", said(p.text.as_ref()), p.target_formation.kind),
        };
        let clerk = match &line.actual {
            None => "nothing".to_owned(),
            Some(a) => format!("{} -> {:?}", said(a.text.as_ref()), a.target_formation.kind),
        };
        println!("t={:.1} after {:?} #{}:", line.t, line.trigger, line.index);
        println!("  robot: {robot}\n  clerk: {clerk}");
    }
    Ok(())
}
