//! Prints the robot's decision log for one closed-loop visit:
//! `cargo run -p hri-edge --features sim --example trace -- MODEL STORE [SEED INDEX]`.

use hri_edge::RobotClerk;
use hri_edge::brain::{Brain, BrainConfig, World};
use hri_policies::predict::Runtime;
use hri_shared::config::StoreLayout;
use hri_sim::{Interpreter, SimParams, Visit, run_session};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(model), Some(store)) = (args.first(), args.get(1)) else {
        anyhow::bail!("usage: trace MODEL STORE [SEED INDEX]");
    };
    let seed = args.get(2).map_or(Ok(3), |s| s.parse())?;
    let index = args.get(3).map_or(Ok(0), |s| s.parse())?;
    let store = StoreLayout::load(store.as_ref())?;
    let (_, rt) = Runtime::load(&std::fs::read(model)?)?;
    let brain = Brain::new(rt, World::from_store(&store), BrainConfig::default(), None);
    let mut clerk = RobotClerk::new(brain, "trace");
    clerk.log = Some(Vec::new());
    let interp = Interpreter::new(&store.catalog);
    let params = SimParams::default();
    let _ = run_session(
        &Visit::new(&store, &params, &interp, seed, index),
        &mut clerk,
    );
    for d in clerk.log.iter().flatten() {
        println!("{}", serde_json::to_string(d)?);
    }
    Ok(())
}
