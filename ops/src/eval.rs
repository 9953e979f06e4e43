//! `hri eval`: judge a model on held-out sessions (`docs/evaluation.md`), or
//! with `--compare` reproduce table 3.1 for every predictor.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use hri_policies::predict::compare::{Figure, Paired, Table, cross_validate};
use hri_policies::predict::{PredictorKind, Runtime, evaluate};
use hri_policies::stats::Proportion;
use hri_shared::config::Catalog;
use hri_sim::Judge;

use crate::learn::{FitArgs, FitProgress, load_sessions};
use crate::svg::{LineChart, Series};

#[derive(Args)]
pub struct EvalArgs {
    /// The bundle to evaluate (not with --compare).
    #[arg(long, required_unless_present = "compare")]
    model: Option<PathBuf>,
    /// Held-out sessions (with --compare: all sessions, dealt into --splits
    /// folds by visit).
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
    /// Splits of the cross-validation by visit (with --compare): each
    /// fold of the sessions is held out once (docs/evaluation.md).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(2..))]
    splits: u64,
    /// Held-out C-S-C decision points judged per split (the thesis: 500).
    #[arg(long, default_value_t = 500)]
    points: usize,
    /// Seed of the folds (default: --seed). Fixing it while varying --seed
    /// separates the nets' training noise from the split's.
    #[arg(long)]
    split_seed: Option<u64>,
    /// The rows to compare (default: every predictor), e.g. nb-1,dnn-3-am.
    #[arg(long, value_enum, value_delimiter = ',')]
    predictors: Vec<crate::learn::Predictor>,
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
    if all.len() < a.splits as usize {
        return Err(crate::output::InputError(format!(
            "--compare needs at least one human-clerk session per split: {} sessions for --splits {}",
            all.len(),
            a.splits
        ))
        .into());
    }
    // A prediction's source is a training utterance of its own split, so
    // one judge that knows every session reads each one as the split's
    // own would.
    let judge = Judge::new(catalog, &all);
    let mut base = a.fit.config()?;
    base.vocabulary = crate::learn::catalog_vocabulary(&a.catalog)?;
    let predictors: Vec<PredictorKind> = if a.predictors.is_empty() {
        PredictorKind::ALL.to_vec()
    } else {
        a.predictors.iter().map(|p| p.0).collect()
    };
    let seed = a.split_seed.unwrap_or(a.fit.seed);
    let k = a.splits as usize;
    let started = std::time::Instant::now();
    let mut bar: Option<(usize, PredictorKind, FitProgress, std::time::Instant)> = None;
    let done = |b: &(usize, PredictorKind, FitProgress, std::time::Instant)| {
        b.2.finish();
        eprintln!(
            "split {}/{k}: {} trained and judged in {:.0} s ({:.0} s so far)",
            b.0 + 1,
            b.1.as_str(),
            b.3.elapsed().as_secs_f64(),
            started.elapsed().as_secs_f64()
        );
    };
    let cmp = cross_validate(
        &all,
        k,
        seed,
        &predictors,
        &base,
        a.points,
        &|line, s| judge.judge(line, s).map(|j| (j.correct, j.proactive)),
        &mut |f, kind, p| {
            if bar.as_ref().is_none_or(|b| (b.0, b.1) != (f, kind)) {
                if let Some(b) = &bar {
                    done(b);
                }
                eprintln!("split {}/{k}: training {}", f + 1, kind.as_str());
                bar = Some((
                    f,
                    kind,
                    FitProgress::new(kind.as_str()),
                    std::time::Instant::now(),
                ));
            }
            if let Some(b) = &bar {
                b.2.update(p);
            }
        },
    )?;
    if let Some(b) = &bar {
        done(b);
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let table = cmp.to_markdown();
    let doc = compare_json(&cmp);
    std::fs::write(a.out.join("table-3-1.md"), &table)?;
    let mut file = serde_json::Map::new();
    file.insert("format".into(), COMPARE_FORMAT.into());
    if let serde_json::Value::Object(m) = &doc {
        file.extend(m.clone());
    }
    std::fs::write(
        a.out.join("table-3-1.json"),
        serde_json::to_string_pretty(&file)? + "\n",
    )?;
    std::fs::write(a.out.join("training-curves.svg"), curves(&cmp))?;
    std::fs::write(a.out.join("attention.svg"), attention(&cmp))?;
    std::fs::write(a.out.join("attention-heatmap.svg"), heatmap(&cmp))?;
    if crate::output::json() {
        crate::output::print_json(COMPARE_FORMAT, &doc);
    } else {
        print!("{table}");
    }
    say!(
        "\nwritten to {} (table-3-1.md, table-3-1.json, training-curves.svg, attention.svg, attention-heatmap.svg)",
        a.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The name and version of the table's JSON (docs/evaluation.md).
const COMPARE_FORMAT: &str = "hri.cli.eval-compare/2";

/// Validation accuracy per epoch of every net, in the first split.
fn curves(cmp: &Table) -> String {
    let rows = cmp.splits.first().map_or(&[][..], |s| s.rows.as_slice());
    let series = rows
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

/// Mean attention per history step at reactive and proactive points over
/// every split (fig. 3.8 as lines over t-3, t-2, t-1).
fn attention(cmp: &Table) -> String {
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

/// Fig. 3.8: one row per judged decision point of the first split, one
/// cell per history step (t-3, t-2, t-1), darker for more attention;
/// proactive rows marked.
fn heatmap(cmp: &Table) -> String {
    use std::fmt::Write as _;
    let rows: Vec<_> = cmp
        .splits
        .iter()
        .take(1)
        .flat_map(|s| s.rows.iter())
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

/// Table 3.1 as JSON (`hri.cli.eval-compare/2`, docs/evaluation.md).
fn compare_json(cmp: &Table) -> serde_json::Value {
    use serde_json::json;
    let share = |p: &Proportion| {
        json!({"share": p.share, "low": p.low, "high": p.high,
               "successes": p.successes, "trials": p.trials})
    };
    let figure = |f: &Figure| {
        json!({"mean": f.mean.mean, "sd": f.mean.sd, "low": f.mean.low, "high": f.mean.high,
               "per_split": f.per_split, "pooled": share(&f.pooled)})
    };
    let paired = |p: &Paired| {
        json!({"against": p.against.as_str(),
               "difference": {"mean": p.difference.mean, "low": p.difference.low,
                              "high": p.difference.high},
               "t_p_value": p.t_p_value,
               "mcnemar": {"won": p.mcnemar.b, "lost": p.mcnemar.c, "exact": p.mcnemar.exact,
                           "statistic": p.mcnemar.statistic, "p_value": p.mcnemar.p_value}})
    };
    let rows: Vec<serde_json::Value> = cmp
        .rows
        .iter()
        .map(|r| {
            json!({
                "predictor": r.predictor.as_str(),
                "behaviour_correctness": figure(&r.correct),
                "reactive": figure(&r.reactive),
                "proactive": figure(&r.proactive),
                "exact": figure(&r.exact),
                "versus_nb1": r.versus_nb1.as_ref().map(paired),
                "classes": r.classes,
                "epochs": r.epochs,
            })
        })
        .collect();
    let splits: Vec<serde_json::Value> = cmp
        .splits
        .iter()
        .map(|s| {
            json!({"points": s.points, "train_sessions": s.train_sessions,
                        "test_sessions": s.test_sessions})
        })
        .collect();
    json!({
        "split_seed": cmp.seed,
        "splits": splits,
        "rows": rows,
        "best": cmp.best.as_ref().map(|(k, p)| json!({"predictor": k.as_str(), "paired": paired(p)})),
    })
}
