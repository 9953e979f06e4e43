//! Publish one session record to a learner, the way a shop's uplink does:
//! the record in the `hri.session` envelope, sent as a Zenoh query on
//! `<prefix>/<store>/<robot>/record/<session>`; the learner answers once
//! the record is on its disk.
//!
//! ```sh
//! hri fleet --config configs/fleet.toml &        # a learner on tcp/127.0.0.1:7447
//! cargo run -p hri-edge --example publish_record -- docs/examples/session-record.jsonl
//! ```
//!
//! Arguments: `RECORD.jsonl [ENDPOINT [ROBOT]]`; the robot defaults to the
//! record's own, else `robot-1`.

use std::path::PathBuf;
use std::time::Duration;

use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::read_session;

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next().map(PathBuf::from) else {
        anyhow::bail!("usage: publish_record RECORD.jsonl [ENDPOINT [ROBOT]]");
    };
    let endpoint = args.next().unwrap_or_else(|| "tcp/127.0.0.1:7447".into());
    let session = read_session(&path)?;
    let robot = args
        .next()
        .or_else(|| session.header.robot.clone())
        .unwrap_or_else(|| "robot-1".into());

    let key = Keys::new("hri")?.record(&session.header.store, &robot, &session.header.session)?;
    let zenoh = hri_net::open_peer(&[endpoint], &[]).await?;
    let reply = hri_edge::send_once(
        &zenoh,
        &key,
        envelope::encode(&session),
        Duration::from_secs(5),
    )
    .await?;
    println!("{key}: {reply:?}");
    zenoh.close().await.map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}
