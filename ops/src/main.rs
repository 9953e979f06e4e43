//! `hri`: the operator's command line. It parses arguments and wires the
//! library crates together; no behaviour lives only here.

mod abstract_cmd;
mod deictic;
mod demo;
mod edge;
mod eval;
mod fleet;
mod keys;
mod learn;
mod records;
mod replay;
mod ros2;
mod sensor_log;
mod sim;
mod svg;
mod train;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "hri",
    version,
    about = "Robot shop clerks that learn from human clerks, run as a fleet"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check and summarize session records (JSON Lines).
    #[command(subcommand)]
    Records(records::RecordsCommand),
    /// Choose how to point to a person or product (thesis ch. 4).
    Deictic(deictic::DeicticArgs),
    /// Fit a model bundle (abstraction + predictor) from session records.
    Train(train::TrainArgs),
    /// Evaluate a bundle on held-out sessions, or compare every predictor (table 3.1).
    Eval(eval::EvalArgs),
    /// Simulate camera-shop visits served by human clerks.
    Sim(sim::SimArgs),
    /// Run the fleet learner (ingest records until Ctrl-C), or list its
    /// stored sessions.
    Fleet(fleet::FleetArgs),
    /// Replay a sensor log (MCAP) through the agent's sanitizer: print the
    /// accepted messages and a summary.
    Replay(replay::ReplayArgs),
    /// The whole fleet on this machine: a router, the learner and three
    /// simulated shops; human clerks teach, the robots then serve.
    Demo(demo::DemoArgs),
    /// A Zenoh router for sites whose edges cannot reach the learner
    /// directly (the learner then connects to it with `mode = "client"`).
    Router {
        /// Endpoints to listen on.
        #[arg(long, default_value = "tcp/127.0.0.1:7448")]
        listen: Vec<String>,
    },
    /// Run a shop's agent: sensors in, robot commands and session records out.
    Edge(edge::EdgeArgs),
    /// Put a store's robot on a ROS 2 graph (rmw_zenoh): commands out as
    /// standard messages, its pose and the people tracker in.
    #[command(name = "ros2-bridge")]
    Ros2Bridge(ros2::Ros2Args),
    /// Sensor logs to session records (fits or loads a store calibration).
    Abstract(abstract_cmd::AbstractArgs),
    /// Signing keys: `hri keys new-learner --out DIR`.
    #[command(subcommand)]
    Keys(keys::KeysCommand),
    /// Sensor logs: publish one to a live agent, recover cut-short ones.
    #[command(subcommand)]
    Log(sensor_log::LogCommand),
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| "info,zenoh=warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Records(c) => records::run(c),
        Command::Deictic(args) => deictic::run(&args),
        Command::Sim(a) => sim::run(a),
        Command::Train(a) => train::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Fleet(args) => fleet::run(&args),
        Command::Replay(args) => replay::run(&args),
        Command::Log(c) => sensor_log::run(c),
        Command::Keys(c) => keys::run(c),
        Command::Abstract(a) => abstract_cmd::run(a),
        Command::Edge(a) => edge::run_edge(a),
        Command::Ros2Bridge(a) => ros2::run(a),
        Command::Demo(a) => demo::run_demo(a),
        Command::Router { listen } => edge::run_router(&listen),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
