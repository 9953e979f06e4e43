//! `hri sim`: simulated visits of one store, as records (and sensor logs
//! with `--logs`), with a progress bar: served by the simulated human
//! clerks, or with `--clerk robot` by the robot's decision loop running a
//! model bundle (the closed-loop evaluation of ch. 2.5 and 3.6).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use hri_edge::brain::{Brain, BrainConfig, World};
use hri_edge::{LoopStats, Misses, RobotClerk, run_robot};
use hri_policies::predict::{Decode, Runtime};
use hri_shared::config::StoreLayout;
use hri_sim::{Interpreter, SimParams, generate};
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Args)]
pub struct SimArgs {
    /// The store layout (configs/stores/*.toml).
    #[arg(long)]
    store: PathBuf,
    #[arg(long, default_value_t = 100)]
    sessions: u64,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder for NNNNN.jsonl records (and NNNNN.mcap sensor logs).
    #[arg(long)]
    out: PathBuf,
    /// Also write MCAP sensor logs (human clerks only).
    #[arg(long)]
    logs: bool,
    /// Who serves the customers.
    #[arg(long, value_enum, default_value_t = ClerkKind::Human)]
    clerk: ClerkKind,
    /// The model bundle the robot runs (with `--clerk robot`).
    #[arg(long, required_if_eq("clerk", "robot"))]
    model: Option<PathBuf>,
    /// Never act on customer yields (the ch. 3.6 baseline).
    #[arg(long)]
    no_yield: bool,
    /// Ablations of the decision (with `--clerk robot`): `factored` turns
    /// the factored choice on (off by default), the others turn off:
    /// presenting a product before describing it on a yield
    /// (`introduce-first`), repeats allowed, the typical in every context, a
    /// pending answer dropped by any newer decision, the delay uncapped,
    /// the customer's words left to the core alone, the answer's wording
    /// not retrieved by what was asked, speaking on after the robot's
    /// goodbye, answers that repeat a fact left undamped (`answer-repeat`),
    /// the answer's form (comparison or not) left to the core and the
    /// nearest asker (`answer-form`).
    #[arg(long, value_delimiter = ',')]
    ablate: Vec<Ablation>,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Ablation {
    Factored,
    NoRepeat,
    ContextWording,
    KeepPending,
    CapDelay,
    Content,
    Retrieval,
    IntroduceFirst,
    StayClosed,
    AnswerRepeat,
    AnswerForm,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ClerkKind {
    Human,
    Robot,
}

pub fn run(a: SimArgs) -> Result<ExitCode> {
    let store = StoreLayout::load(&crate::configs::resolve(&a.store)?)?;
    let bar = ProgressBar::new(a.sessions);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} sessions {elapsed} (eta {eta})")
            .context("progress bar template")?,
    );
    let params = SimParams::default();
    if a.clerk == ClerkKind::Robot {
        let r = robot(&a, &store, &params, &bar);
        bar.finish_and_clear();
        return r;
    }
    let m = generate(&store, &params, a.sessions, a.seed, &a.out, a.logs, |n| {
        bar.set_position(n)
    })?;
    bar.finish_and_clear();
    println!(
        "{} sessions of {} written to {}; human clerk: behaviour correctness {:.1} %, proactivity {:.1} %, ASR correctness {:.1} %",
        a.sessions,
        store.store,
        a.out.display(),
        100.0 * m.behaviour_correctness(),
        100.0 * m.proactivity(),
        100.0 * m.asr_correctness()
    );
    Ok(ExitCode::SUCCESS)
}

fn robot(
    a: &SimArgs,
    store: &StoreLayout,
    params: &SimParams,
    bar: &ProgressBar,
) -> Result<ExitCode> {
    let path = a.model.as_ref().context("--clerk robot needs --model")?;
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let (manifest, mut rt) =
        Runtime::load(&bytes).with_context(|| format!("loading {}", path.display()))?;
    let off = |x: Ablation| !a.ablate.contains(&x);
    rt.set_decode(Decode {
        factored: a.ablate.contains(&Ablation::Factored),
        no_repeat: off(Ablation::NoRepeat),
        context_wording: off(Ablation::ContextWording),
        content: off(Ablation::Content),
        retrieval: off(Ablation::Retrieval),
        introduce_first: off(Ablation::IntroduceFirst),
        stay_closed: off(Ablation::StayClosed),
        answer_repeat: off(Ablation::AnswerRepeat),
        answer_form: off(Ablation::AnswerForm),
    });
    let cfg = BrainConfig {
        yields: !a.no_yield,
        keep_pending: off(Ablation::KeepPending),
        cap_delay: off(Ablation::CapDelay),
        ..BrainConfig::default()
    };
    let brain = Brain::new(rt, World::from_store(store), cfg, None);
    let yields = brain.yields_on();
    let id = format!("robot-{}", manifest.predictor);
    let mut clerk = RobotClerk::new(brain, &id);
    let mut ls = LoopStats::default();
    let coder = Interpreter::new(&store.catalog);
    let mut misses = Misses::default();
    let m = run_robot(
        store,
        params,
        &mut clerk,
        a.sessions,
        a.seed,
        Some(&a.out),
        |n, s| {
            ls.add(&LoopStats::of(s));
            misses.add(&Misses::of(s, &coder));
            bar.set_position(n)
        },
    )?;
    let s = clerk.stats;
    println!(
        "{} closed-loop sessions of {} written to {}; robot {} ({}, yields {}): behaviour correctness {:.1} % ({}/{}), proactivity {:.1} % ({}/{}), ASR correctness {:.1} %",
        a.sessions,
        store.store,
        a.out.display(),
        path.display(),
        manifest.predictor,
        if yields { "on" } else { "off" },
        100.0 * m.behaviour_correctness(),
        m.customer_ok + m.yields_ok,
        m.customer_actions + m.yields,
        100.0 * m.proactivity(),
        m.yields_ok,
        m.yields,
        100.0 * m.asr_correctness()
    );
    println!(
        "  robot actions {} ({} acceptable), decisions {} ({} on yields), points {}, re-plans {}, errors {}",
        m.clerk_actions, m.clerk_ok, s.decisions, s.yield_decisions, s.points, s.replans, s.errors
    );
    println!(
        "  repeated facts {:.1} % ({}/{} robot utterances), unanswered customer actions {:.1} % ({}/{})",
        100.0 * ls.repeated_share(),
        ls.repeated_facts,
        ls.robot_utterances,
        100.0 * ls.unanswered_share(),
        ls.unanswered,
        ls.customer_actions
    );
    misses.add_silent_yields(&m);
    print!("{}", misses.table());
    Ok(ExitCode::SUCCESS)
}
