//! `hri`: the operator's command line. It parses arguments and wires the
//! library crates together; no behaviour lives only here.

#![cfg_attr(not(test), warn(clippy::unwrap_used))]
// The argument structs' doc comments are clap's `--help` text, written for
// a terminal: `[edge]` is a TOML table and `<time>` a placeholder, not
// rustdoc links or HTML; rewriting them for rustdoc would change the help.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

#[macro_use]
mod output;
mod abstract_cmd;
mod configs;
mod deictic;
mod demo;
mod edge;
mod edge_report;
mod eval;
mod fleet;
mod keys;
mod learn;
mod metrics;
mod records;
mod replay;
mod ros2;
mod router;
mod runs;
mod sensor_log;
mod sim;
mod site;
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
    /// Print the command's summary as one JSON document on stdout (people's
    /// lines go to stderr): records stats, eval, train, demo, fleet status,
    /// fleet sessions, fleet runs, fleet train-now.
    #[arg(long, global = true)]
    json: bool,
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
        /// Endpoints to listen on (default `tcp/127.0.0.1:7448`, or the
        /// config file's).
        #[arg(long)]
        listen: Vec<String>,
        /// A Zenoh JSON5 router config, e.g. `configs/secure/router.json5`:
        /// user/password authentication and access control.
        #[arg(long)]
        config: Option<std::path::PathBuf>,
    },
    /// Run a shop's agent: sensors in, robot commands and session records out.
    Edge(edge::EdgeArgs),
    /// Put a store's robot on a ROS 2 graph (rmw_zenoh): commands out as
    /// standard messages, its pose and the people tracker in.
    #[command(name = "ros2-bridge")]
    Ros2Bridge(ros2::Ros2Args),
    /// Sensor logs to session records (fits or loads a store calibration).
    Abstract(abstract_cmd::AbstractArgs),
    /// Signing keys and Zenoh identities: `hri keys new-learner|new-fleet|new-site`.
    #[command(subcommand)]
    Keys(keys::KeysCommand),
    /// Sensor logs: publish one to a live agent, recover cut-short ones.
    #[command(subcommand)]
    Log(sensor_log::LogCommand),
    /// Print a shell completion script: `hri completions bash >
    /// ~/.local/share/bash-completion/completions/hri`.
    Completions {
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    output::set_json(cli.json);
    // Library lines only from WARN unless RUST_LOG asks; our own crates'
    // at info, except in the demo, which tells its own story on stdout.
    // There Zenoh's only from ERROR: its two warnings on every start
    // ("Scouting delay elapsed ...", "Gossip is disabled ...") are what
    // our configuration asks for (scouting and gossip off), not news.
    // Colour only on a terminal.
    use std::io::IsTerminal;
    let default_filter = match cli.command {
        Command::Demo(_) => "warn,zenoh=error".to_owned(),
        _ => "warn,hri=info,hri_edge=info,hri_fleet=info,hri_net=info,hri_policies=info,\
              hri_sim=info,hri_shared=info"
            .to_owned(),
    };
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| default_filter.into()),
        )
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr)
        .init();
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
        Command::Router { listen, config } => router::run_router(&listen, config),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            clap_complete::generate(shell, &mut Cli::command(), "hri", &mut std::io::stdout());
            Ok(ExitCode::SUCCESS)
        }
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            if output::is_input_error(&e) {
                ExitCode::from(output::INPUT_ERROR)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
