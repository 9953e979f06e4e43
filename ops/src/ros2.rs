//! `hri ros2-bridge --config configs/stores/X.toml`: puts the store's robot
//! on a ROS 2 graph (rmw_zenoh), beside its edge agent: the agent's
//! commands go out as standard messages, the robot's pose and the shop's
//! people tracker come back in. No ROS install is needed.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;
use hri_ros2::{Bridge, BridgeConfig, Topics};
use hri_shared::config::{EdgeConfig, StoreLayout, ZenohMode};
use hri_shared::keys::Keys;

#[derive(Args)]
pub struct Ros2Args {
    /// The store file (configs/stores/*.toml): store, robot, prefix and
    /// Zenoh endpoints come from its [edge] table.
    #[arg(long)]
    config: PathBuf,
    /// Override the configured robot id.
    #[arg(long)]
    robot: Option<String>,
    /// Override the configured Zenoh endpoints: the router the ROS 2 nodes
    /// use (rmw_zenoh's default is tcp/127.0.0.1:7447).
    #[arg(long)]
    connect: Vec<String>,
    /// ROS_DOMAIN_ID of the robot's graph [default: $ROS_DOMAIN_ID, else 0].
    #[arg(long)]
    domain: Option<u32>,
    /// Namespace of the bridge's topics.
    #[arg(long, default_value = "/hri")]
    namespace: String,
    /// The node name shown by `ros2 node list`.
    #[arg(long, default_value = "hri_bridge")]
    node: String,
    /// Print a line with the message counts this often (s; 0: never).
    #[arg(long, default_value_t = 30)]
    progress_every: u64,
}

pub fn run(a: Ros2Args) -> Result<ExitCode> {
    let store = StoreLayout::load(&a.config)?;
    let mut cfg = EdgeConfig::load(&a.config)?;
    if let Some(r) = &a.robot {
        cfg.robot = r.clone();
    }
    if !a.connect.is_empty() {
        cfg.zenoh.connect = a.connect.clone();
        cfg.zenoh.listen = Vec::new();
    }
    // A client of the robot's router: routers route between their clients
    // and the ROS 2 nodes (peers), whatever gossip the router runs.
    cfg.zenoh.mode.get_or_insert(ZenohMode::Client);
    let keys =
        Keys::new(&cfg.prefix).with_context(|| format!("{}: [edge] prefix", a.config.display()))?;
    let domain = match (a.domain, std::env::var("ROS_DOMAIN_ID")) {
        (Some(d), _) => d,
        (None, Ok(v)) if !v.is_empty() => v
            .parse()
            .with_context(|| format!("ROS_DOMAIN_ID={v:?} is not a domain number"))?,
        _ => 0,
    };
    let topics = Topics::under(&a.namespace);
    let bridge_cfg = BridgeConfig {
        keys,
        store: store.store.clone(),
        robot: cfg.robot.clone(),
        domain,
        node: a.node.clone(),
        topics: topics.clone(),
    };
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    rt.block_on(async move {
        let session = hri_net::open(&cfg.zenoh).await?;
        let bridge = Bridge::start(&session, bridge_cfg).await?;
        println!(
            "hri ros2-bridge: node /{} on ROS domain {}, robot {}/{}",
            a.node, domain, store.store, cfg.robot
        );
        println!(
            "  out: {} (geometry_msgs/msg/PoseStamped), {} (std_msgs/msg/String), {} (geometry_msgs/msg/PointStamped)",
            topics.goal, topics.say, topics.point
        );
        println!(
            "  in:  {} (people_msgs/msg/People), {} (geometry_msgs/msg/PoseStamped), {} (std_msgs/msg/String)",
            topics.tracks, topics.robot_pose, topics.speech_done
        );
        {
            use hri_ros2::rep155;
            println!(
                "  in (REP-155): {} (hri_msgs/msg/IdsList), {} (tf2_msgs/msg/TFMessage, person_<id> in map), {} (std_msgs/msg/String), {} (hri_msgs/msg/LiveSpeech)",
                rep155::TRACKED,
                rep155::TF,
                rep155::VOICE_ID,
                rep155::SPEECH
            );
        }
        let every = Duration::from_secs(a.progress_every.max(1));
        let mut tick = tokio::time::interval(every);
        tick.tick().await;
        loop {
            tokio::select! {
                r = tokio::signal::ctrl_c() => { r?; break }
                _ = tick.tick(), if a.progress_every > 0 => {
                    let c = bridge.counts();
                    println!("commands {}, tracker frames {}, feedback {}, utterances {}, skipped {}", c.commands, c.tracks, c.feedback, c.speech, c.skipped);
                }
            }
        }
        let c = bridge.stop().await;
        println!(
            "stopped: commands {}, tracker frames {}, feedback {}, utterances {}, skipped {}",
            c.commands, c.tracks, c.feedback, c.speech, c.skipped
        );
        let _ = session.close().await;
        Ok(ExitCode::SUCCESS)
    })
}
