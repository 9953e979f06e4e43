//! Watch what one robot is told: subscribe to
//! `<prefix>/<store>/<robot>/cmd/*` and print each `hri.cmd/1` command
//! (docs/commands.md). This is all a robot bridge needs from us.
//!
//! ```sh
//! cargo run -p hri-edge --example subscribe_commands -- tcp/127.0.0.1:7447 store-a robot-1
//! ```
//!
//! Arguments: `[ENDPOINT [STORE [ROBOT]]]`. It connects to the endpoint
//! (a router or an agent that listens) and runs until Ctrl-C.

use hri_shared::command::RobotCommand;
use hri_shared::keys::Keys;

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let endpoint = args.next().unwrap_or_else(|| "tcp/127.0.0.1:7447".into());
    let store = args.next().unwrap_or_else(|| "store-a".into());
    let robot = args.next().unwrap_or_else(|| "robot-1".into());

    let key = Keys::new("hri")?.cmd(&store, &robot, "*")?;
    let zenoh = hri_net::open_peer(&[endpoint], &[]).await?;
    let commands = zenoh
        .declare_subscriber(&key)
        .await
        .map_err(|e| anyhow::anyhow!("subscribing to {key}: {e}"))?;
    println!("listening on {key}");
    loop {
        tokio::select! {
            sample = commands.recv_async() => {
                let sample = sample.map_err(|e| anyhow::anyhow!("{e}"))?;
                match RobotCommand::from_json(&sample.payload().to_bytes()) {
                    Ok(c) => println!("#{} t={:.2} {:?}", c.seq, c.t, c.body),
                    Err(e) => eprintln!("{}: not an hri.cmd/1 command: {e}", sample.key_expr()),
                }
            }
            _ = tokio::signal::ctrl_c() => break,
        }
    }
    Ok(())
}
