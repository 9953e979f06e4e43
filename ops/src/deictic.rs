//! `hri deictic`: answer a deictic scene file, plot the utility curves of
//! the six behaviours, or print the simulated-crowd report.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use hri_policies::deictic::Scenario;
use hri_policies::deictic::utility_curves;
use hri_policies::deictic::{Behaviour, Objective, Params, crowd_report, scene, to_markdown};
use hri_shared::deictic::{Pointing, SCENE_VERSION, parse_scene};

use crate::svg::{LineChart, Series};

/// Arguments of `hri deictic`.
#[derive(Debug, Clone, clap::Args)]
pub struct DeicticArgs {
    /// Scene file (format hri.deictic/1, docs/deictic-scene.md), `-` for
    /// stdin; the answer is printed as one JSON object.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Answer with the object-reference baseline (understandability only).
    #[arg(long)]
    pub baseline: bool,
    /// Draw the six behaviours' utility against D_T to this SVG file (for
    /// the scene's scenario and referent distance when --scene is given).
    #[arg(long, value_name = "OUT.svg")]
    pub plot: Option<PathBuf>,
    /// Scenario of the plot without --scene.
    #[arg(long, default_value = "open-known", value_parser = scenario_parser())]
    pub scenario: Scenario,
    /// Robot -> referent distance of the plot without --scene (m).
    #[arg(long, default_value_t = 5.0)]
    pub distance: f64,
    /// People besides the referent in the gaze cone at the plot's right end.
    #[arg(long, default_value_t = 40)]
    pub max_people: u32,
    /// Print the simulated-crowd report (Markdown) to standard output.
    #[arg(long)]
    pub crowd_report: bool,
    /// Seed of the simulated crowds.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Scenes per batch of the crowd report.
    #[arg(long, default_value_t = 1000)]
    pub scenes: usize,
}

/// The scenarios as a closed set of choices (listed by `--help` and the
/// shell completions).
fn scenario_parser() -> impl clap::builder::TypedValueParser<Value = Scenario> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(Scenario::ALL.iter().map(|s| s.name()))
        .try_map(|name| parse_scenario(&name))
}

fn parse_scenario(name: &str) -> Result<Scenario, String> {
    Scenario::parse(name).ok_or_else(|| {
        let names: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
        format!(
            "unknown scenario {name:?}, expected one of {}",
            names.join(", ")
        )
    })
}

/// Runs the subcommand; errors name the file and what was expected.
pub fn run(args: &DeicticArgs) -> anyhow::Result<ExitCode> {
    if args.scene.is_none() && args.plot.is_none() && !args.crowd_report {
        bail!("nothing to do: give --scene FILE, --plot OUT.svg or --crowd-report");
    }
    if args.crowd_report {
        let r = crowd_report(args.seed, args.scenes, &Params::default())?;
        print!("{}", to_markdown(&r));
    }
    let mut plot_input = (args.scenario, args.distance, Params::default());
    if let Some(path) = &args.scene {
        let file = read_scene(path)?;
        let objective = if args.baseline {
            Objective::Understandability
        } else {
            Objective::Utility
        };
        let output = scene::answer(&file, objective)
            .with_context(|| format!("{}: cannot evaluate the scene", path.display()))?;
        println!("{}", serde_json::to_string_pretty(&output)?);
        let (s, params) = scene::from_file(&file)?;
        let scenario = Scenario::of(&s.referent.identity, s.conversation);
        plot_input = (scenario, s.robot.pos().dist(s.referent.position), params);
    }
    if let Some(out) = &args.plot {
        let (scenario, distance, params) = plot_input;
        let svg = plot(scenario, distance, args.max_people, &params)?;
        std::fs::write(out, svg).with_context(|| format!("writing plot {}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn read_scene(path: &Path) -> anyhow::Result<hri_shared::deictic::SceneFile> {
    // `-`: the scene comes on stdin.
    let text = if path.as_os_str() == "-" {
        let mut t = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut t).context("reading stdin")?;
        t
    } else {
        let path = crate::configs::resolve(path)?;
        std::fs::read_to_string(&path)
            .with_context(|| format!("reading scene file {}", path.display()))?
    };
    parse_scene(&text).with_context(|| {
        format!(
            "{}: expected a deictic scene {SCENE_VERSION:?} (see docs/deictic-scene.md)",
            path.display()
        )
    })
}

fn label(b: Behaviour) -> String {
    let p = match b.pointing {
        Pointing::Gaze => "gaze only",
        Pointing::Casual => "casual",
        Pointing::Precise => "precise",
    };
    if b.descriptive {
        format!("{p} + term")
    } else {
        p.to_string()
    }
}

/// The utility curves as an SVG chart. The y axis shows the best three
/// behaviours everywhere; worse ones may leave it at the bottom, as in
/// fig. 4.10 of the thesis.
fn plot(
    scenario: Scenario,
    distance: f64,
    max_people: u32,
    params: &Params,
) -> anyhow::Result<String> {
    let curves = utility_curves(scenario, distance, max_people, params)?;
    let mut chart = LineChart::new(
        format!(
            "Behaviour utility, {} (referent at {distance:.2} m)",
            scenario.title()
        ),
        "D_T of the gaze cone",
        "behaviour utility",
    );
    let steps = curves.first().map_or(0, |c| c.points.len());
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for i in 0..steps {
        let mut at: Vec<f64> = curves.iter().map(|c| c.points[i].1.utility).collect();
        at.sort_by(|a, b| b.total_cmp(a));
        hi = hi.max(at[0]);
        lo = lo.min(at[at.len().min(3) - 1]);
    }
    let margin = (hi - lo).abs().max(1e-3) * 0.05;
    chart.y_range = Some((lo - margin, hi + margin));
    for c in &curves {
        let colour = match c.behaviour.pointing {
            Pointing::Gaze => "#1f77b4",
            Pointing::Casual => "#ff7f0e",
            Pointing::Precise => "#d62728",
        };
        let mut s = Series::new(
            label(c.behaviour),
            c.points.iter().map(|(x, u)| (*x, u.utility)).collect(),
        );
        s.colour = Some(colour.to_string());
        s.dashed = c.behaviour.descriptive;
        chart.series.push(s);
    }
    Ok(chart.to_svg())
}
