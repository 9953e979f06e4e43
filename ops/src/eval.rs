//! `hri eval`: judge a model on held-out sessions (`docs/evaluation.md`), or
//! with `--compare` reproduce table 3.1 for every predictor.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use hri_policies::predict::compare::{self, Comparison};
use hri_policies::predict::{PredictorKind, Runtime, evaluate};
use hri_policies::stats::Proportion;
use hri_shared::config::Catalog;
use hri_shared::record::Session;
use hri_sim::Judge;

use crate::learn::{FitArgs, FitProgress, load_sessions};
use crate::svg::{LineChart, Series};

#[derive(Args)]
pub struct EvalArgs {
    /// The bundle to evaluate (not with --compare).
    #[arg(long, required_unless_present = "compare")]
    model: Option<PathBuf>,
    /// Held-out sessions (with --compare: all sessions, split by --test-share).
    #[arg(long, required = true, num_args = 1..)]
    sessions: Vec<PathBuf>,
    /// Where the JSON lines go, `-` for stdout (with --compare: a folder
    /// for the table and plots).
    #[arg(long)]
    out: PathBuf,
    /// Training sessions whose truth says what a predicted typical utterance
    /// meant; without them the simulator's interpreter reads the text.
    #[arg(long, num_args = 1..)]
    reference: Vec<PathBuf>,
    /// The catalog the interpreter knows products and features from.
    #[arg(long, env = "HRI_CATALOG", default_value = "configs/catalog.toml")]
    catalog: PathBuf,
    /// Train and judge every predictor on the same held-out points.
    #[arg(long)]
    compare: bool,
    #[arg(long, default_value_t = 0.2)]
    test_share: f64,
    #[arg(long, default_value_t = 500)]
    points: usize,
    /// Seed of the train/test split (default: --seed). Fixing it while
    /// varying --seed separates the nets' training noise from the split's.
    #[arg(long)]
    split_seed: Option<u64>,
    #[command(flatten)]
    fit: FitArgs,
}

pub fn run(mut a: EvalArgs) -> Result<ExitCode> {
    a.catalog = crate::configs::resolve(&a.catalog)?;
    let catalog = Catalog::load(&a.catalog)?;
    if a.compare {
        return run_compare(&a, &catalog);
    }
    let model = a
        .model
        .as_ref()
        .context("--model is required without --compare")?;
    let bytes = std::fs::read(model).with_context(|| format!("reading {}", model.display()))?;
    let (manifest, rt) =
        Runtime::load(&bytes).with_context(|| format!("loading {}", model.display()))?;
    let test = load_sessions(&a.sessions, false)?;
    let reference = if a.reference.is_empty() {
        Vec::new()
    } else {
        load_sessions(&a.reference, false)?
    };
    let judge = Judge::new(&catalog, &reference);
    let evaluated = evaluate(&rt, &test)?;
    let to_stdout = a.out.as_os_str() == "-";
    if to_stdout && crate::output::json() {
        return Err(crate::output::InputError(
            "--out - and --json both want stdout: write the predictions to a file".into(),
        )
        .into());
    }
    let sink: Box<dyn Write> = if to_stdout {
        crate::output::take_stdout();
        Box::new(std::io::stdout().lock())
    } else {
        if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        Box::new(
            std::fs::File::create(&a.out)
                .with_context(|| format!("creating {}", a.out.display()))?,
        )
    };
    let mut out = std::io::BufWriter::new(sink);
    let (mut judged, mut correct, mut exact) = (0, 0, 0);
    let (mut pro, mut pro_ok) = (0, 0);
    for e in &evaluated {
        serde_json::to_writer(&mut out, &e.line)?;
        out.write_all(b"\n")?;
        exact += usize::from(e.exact);
        if let Some(j) = judge.judge(&e.line, &test[e.session]) {
            judged += 1;
            correct += usize::from(j.correct);
            if j.proactive {
                pro += 1;
                pro_ok += usize::from(j.correct);
            }
        }
    }
    out.flush()?;
    drop(out);
    if crate::output::json() {
        let share = |p: Proportion| {
            serde_json::json!({"share": p.share, "low": p.low, "high": p.high,
                               "successes": p.successes, "trials": p.trials})
        };
        crate::output::print_json(
            "hri.cli.eval/1",
            &serde_json::json!({
                "model": {"predictor": manifest.predictor, "version": manifest.version, "file": model},
                "decision_points": evaluated.len(),
                "exact": share(Proportion::new(exact, evaluated.len())),
                "judged": judged,
                "behaviour_correctness": (judged > 0).then(|| share(Proportion::new(correct, judged))),
                "reactive": (judged > 0).then(|| share(Proportion::new(correct - pro_ok, judged - pro))),
                "proactive": (judged > 0).then(|| share(Proportion::new(pro_ok, pro))),
                "out": a.out,
            }),
        );
    }
    say!(
        "model                   {} {} ({})",
        manifest.predictor,
        manifest.version,
        model.display()
    );
    say!("decision points         {}", evaluated.len());
    say!(
        "exact-action accuracy   {}",
        pct(&Proportion::new(exact, evaluated.len()))
    );
    if judged > 0 {
        say!(
            "behaviour correctness   {} over {judged} judged points",
            pct(&Proportion::new(correct, judged))
        );
        say!(
            "  reactive              {}",
            pct(&Proportion::new(correct - pro_ok, judged - pro))
        );
        say!(
            "  proactive             {}",
            pct(&Proportion::new(pro_ok, pro))
        );
    } else {
        say!("behaviour correctness   - (the sessions carry no truth)");
    }
    say!("predictions written to  {}", a.out.display());
    Ok(ExitCode::SUCCESS)
}

fn pct(p: &Proportion) -> String {
    format!(
        "{:.1} % [{:.1}, {:.1}] ({}/{})",
        100.0 * p.share,
        100.0 * p.low,
        100.0 * p.high,
        p.successes,
        p.trials
    )
}

fn run_compare(a: &EvalArgs, catalog: &Catalog) -> Result<ExitCode> {
    let all = load_sessions(&a.sessions, true)?;
    if all.len() < 2 {
        bail!("--compare needs at least two sessions to hold some out");
    }
    let (tr, te) = compare::split(all.len(), a.test_share, a.split_seed.unwrap_or(a.fit.seed));
    let train: Vec<Session> = tr.iter().map(|&i| all[i].clone()).collect();
    let test: Vec<Session> = te.iter().map(|&i| all[i].clone()).collect();
    let judge = Judge::new(catalog, &train);
    let mut base = a.fit.config()?;
    base.vocabulary = crate::learn::catalog_vocabulary(&a.catalog)?;
    let mut bars: Vec<(PredictorKind, FitProgress)> = Vec::new();
    let cmp = compare::compare(
        &train,
        &test,
        &PredictorKind::ALL,
        &base,
        a.points,
        &|line, s| judge.judge(line, s).map(|j| (j.correct, j.proactive)),
        &mut |k, p| {
            if bars.last().is_none_or(|(last, _)| *last != k) {
                if let Some((_, b)) = bars.last() {
                    b.finish();
                }
                eprintln!("training {}", k.as_str());
                bars.push((k, FitProgress::new(k.as_str())));
            }
            if let Some((_, b)) = bars.last() {
                b.update(p);
            }
        },
    )?;
    if let Some((_, b)) = bars.last() {
        b.finish();
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let table = cmp.to_markdown();
    std::fs::write(a.out.join("table-3-1.md"), &table)?;
    std::fs::write(a.out.join("training-curves.svg"), curves(&cmp))?;
    std::fs::write(a.out.join("attention.svg"), attention(&cmp))?;
    std::fs::write(a.out.join("attention-heatmap.svg"), heatmap(&cmp))?;
    if crate::output::json() {
        crate::output::print_json("hri.cli.eval-compare/1", &compare_json(&cmp));
    } else {
        print!("{table}");
    }
    say!(
        "\nwritten to {} (table-3-1.md, training-curves.svg, attention.svg, attention-heatmap.svg)",
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Validation accuracy per epoch of every net.
fn curves(cmp: &Comparison) -> String {
    let series = cmp
        .rows
        .iter()
        .filter(|r| !r.curve.is_empty())
        .map(|r| {
            Series::new(
                r.predictor.as_str(),
                r.curve
                    .iter()
                    .filter_map(|e| e.val_accuracy.map(|v| (e.epoch as f64, v as f64)))
                    .collect(),
            )
        })
        .collect();
    let mut chart = LineChart::new(
        "Validation accuracy while training",
        "epoch",
        "validation accuracy",
    );
    chart.series = series;
    chart.to_svg()
}

/// Mean attention per history step at reactive and proactive points
/// (fig. 3.8 as lines over t-3, t-2, t-1).
fn attention(cmp: &Comparison) -> String {
    let mut series = Vec::new();
    for r in &cmp.rows {
        if let Some((re, pro)) = r.attention {
            let pts = |v: [f64; 3]| (0..3).map(|s| (s as f64 - 3.0, v[s])).collect::<Vec<_>>();
            series.push(Series::new(
                format!("{} reactive", r.predictor.as_str()),
                pts(re),
            ));
            series.push(Series::new(
                format!("{} proactive", r.predictor.as_str()),
                pts(pro),
            ));
        }
    }
    let mut chart = LineChart::new(
        "Attention over the history (t-3, t-2, t-1)",
        "history step",
        "mean attention",
    );
    chart.series = series;
    chart.y_range = Some((0.0, 1.0));
    chart.to_svg()
}

/// Fig. 3.8: one row per judged decision point, one cell per history step
/// (t-3, t-2, t-1), darker for more attention; proactive rows marked.
fn heatmap(cmp: &Comparison) -> String {
    use std::fmt::Write as _;
    let rows: Vec<_> = cmp
        .rows
        .iter()
        .flat_map(|r| r.attention_rows.iter())
        .collect();
    let (cell_w, cell_h, left, top) = (60.0, 12.0, 90.0, 40.0);
    let width = left + 3.0 * cell_w + 20.0;
    let height = top + rows.len().max(1) as f64 * cell_h + 20.0;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" font-family=\"sans-serif\" font-size=\"10\">\n<text x=\"{left}\" y=\"14\" font-size=\"12\">DNN-3-AM attention per decision point</text>\n"
    );
    for (k, label) in ["t-3", "t-2", "t-1"].iter().enumerate() {
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"32\" text-anchor=\"middle\">{label}</text>",
            left + (k as f64 + 0.5) * cell_w
        );
    }
    for (i, (a, proactive)) in rows.iter().enumerate() {
        let y = top + i as f64 * cell_h;
        let tag = if *proactive { "proactive" } else { "reactive" };
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{tag}</text>",
            left - 6.0,
            y + cell_h - 2.0
        );
        for (k, v) in a.iter().enumerate() {
            let shade = (255.0 * (1.0 - v.clamp(0.0, 1.0))) as u8;
            let _ = writeln!(
                s,
                "<rect x=\"{}\" y=\"{y}\" width=\"{cell_w}\" height=\"{cell_h}\" fill=\"rgb({shade},{shade},255)\"><title>{v:.2}</title></rect>",
                left + k as f64 * cell_w
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

/// Table 3.1 as JSON: one object per predictor (docs/commands.md).
fn compare_json(cmp: &Comparison) -> serde_json::Value {
    let share = |p: &Proportion| {
        serde_json::json!({"share": p.share, "low": p.low, "high": p.high,
                           "successes": p.successes, "trials": p.trials})
    };
    let rows: Vec<serde_json::Value> = cmp
        .rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "predictor": r.predictor.as_str(),
                "behaviour_correctness": share(&r.correct),
                "reactive": share(&r.reactive),
                "proactive": share(&r.proactive),
                "exact": share(&r.exact),
                "versus_nb1": r.versus_nb1.map(|(chi2, p)| serde_json::json!({"chi2": chi2, "p_value": p})),
                "classes": r.classes,
                "epochs": r.curve.len(),
            })
        })
        .collect();
    serde_json::json!({
        "points": cmp.points,
        "train_sessions": cmp.train_sessions,
        "test_sessions": cmp.test_sessions,
        "rows": rows,
    })
}
