//! Fitting a model bundle from session records: the abstraction (text
//! models, clerk speech clusters), the training set of decision points,
//! and the predictor.
//!
//! Architecture invariant: fitting never reads `truth`. Records are
//! stripped on entry, so the same records with or without truth give the
//! same bundle bytes.

use std::collections::BTreeMap;

use hri_shared::bundle::{self, Manifest};
use hri_shared::record::{FormationKind, Session};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::encoder::StepInput;
use super::fit_config::FitConfig;
use super::model::{Core, Golden, KnnResponse, Model};
use super::rows::StepRows;
use super::source::{SessionSource, Utterances};
use super::space::{SourceRef, SpeechCluster};
use super::{ActionSpace, Encoder, PredictError, PredictorKind, RobotAction, Runtime};
use crate::actions::{
    self, DecisionPoint, DelayTable, HISTORY, Response, Step, StepKind, TurnModel,
};
use crate::bayes::NaiveBayes;
use crate::knn::KdTree;
use crate::nn::{self, Arch, EpochReport, Net, Samples};
use crate::text::{KeywordModel, TextModel, cluster_utterances};

/// The thesis's measured yield threshold, used when the data has no two
/// clerk actions in a row to measure one.
pub const DEFAULT_YIELD_THRESHOLD: f64 = 3.52;

/// What fitting reports as it goes, for a progress bar.
pub enum Progress<'a> {
    /// A stage begins (its name).
    Stage(&'a str),
    /// A network finished an epoch.
    Epoch(&'a EpochReport),
}

/// The inputs of the step sequence for one decision point, oldest first.
pub fn history_inputs<'a>(
    session: &'a Session,
    steps: &[Step],
    dp: &DecisionPoint,
) -> [StepInput<'a>; HISTORY] {
    dp.history
        .map(|h| h.map_or(StepInput::Pad, |k| step_input(session, steps, k)))
}

/// What step `k` of a session's step list is, for the encoder.
pub(super) fn step_input<'a>(session: &'a Session, steps: &[Step], k: usize) -> StepInput<'a> {
    let st = steps[k];
    match st.kind {
        StepKind::Action(i) => StepInput::Action {
            side: st.side,
            action: &session.actions[i],
        },
        StepKind::Yield { after } => StepInput::Yield {
            side: st.side,
            after: after.map(|i| &session.actions[i]),
        },
    }
}

/// The first action index after the history a decision point may
/// remember: clerk actions before it are the session's memory there.
pub fn memory_horizon(steps: &[Step], dp: &DecisionPoint) -> usize {
    match steps[dp.trigger].kind {
        StepKind::Action(i) => i,
        StepKind::Yield { after } => after.map_or(0, |j| j + 1),
    }
}

/// A decision point with everything the trainer needs about its response.
pub(super) struct Example {
    pub(super) session: usize,
    pub(super) dp: DecisionPoint,
    pub(super) action: Option<RobotAction>,
    pub(super) delay: f64,
}

/// The decision points of a set of sessions with their steps (one step
/// list per session).
pub fn training_set(
    sessions: &[Session],
    yields: bool,
    yield_threshold: f64,
) -> Vec<(Vec<Step>, Vec<DecisionPoint>)> {
    let turn = if yields {
        TurnModel::Yields
    } else {
        TurnModel::Pairs
    };
    sessions
        .iter()
        .map(|s| actions::decision_points(s, turn, yield_threshold))
        .collect()
}

/// Fits a bundle on sessions in memory: [`fit_from`] with the slice as
/// its source.
pub fn fit(
    sessions: &[Session],
    cfg: &FitConfig,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Manifest, Vec<u8>), PredictError> {
    fit_from(&sessions, cfg, progress)
}

/// Fits a bundle; returns its manifest and bytes. The stages, in order:
/// `abstraction` (text models and clerk speech clusters), `examples`
/// (decision points with their responses as classes, and each cluster's
/// wordings per context), `encode` (the joint state vectors with the
/// session memory), `train` (the predictor) and [`bundle`].
///
/// The sessions are read from `source` twice, one session held at a time:
/// the first pass keeps the speech (each distinct text once, with where
/// it was said), which the text models, the clustering, the wordings, the
/// answer model and the bundle read; the second makes each session's
/// decision points and encodes their rows (see [`super::points`]). No
/// stage holds every session, so memory grows with the rows, not the
/// records.
pub fn fit_from(
    source: &dyn SessionSource,
    cfg: &FitConfig,
    progress: &mut dyn FnMut(Progress),
) -> Result<(Manifest, Vec<u8>), PredictError> {
    let utterances = Utterances::read(source)?;
    if utterances.session_ids.is_empty() {
        return Err(PredictError::NoData("no sessions".into()));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let abs = abstraction(&utterances, cfg, &mut rng, progress)?;
    let threshold = actions::threshold_of_gaps(&utterances.gaps).unwrap_or(DEFAULT_YIELD_THRESHOLD);
    progress(Progress::Stage("building decision points"));
    let (ex, rows) = super::points::read(
        source,
        &utterances,
        cfg,
        threshold,
        abs.clusters,
        &abs.cluster_of,
        &abs.encoder,
    )?;
    progress(Progress::Stage("training the predictor"));
    let (core, metrics, val_idx) = train(
        &utterances,
        cfg,
        &ex,
        &abs.encoder,
        &rows,
        &mut rng,
        progress,
    )?;
    let mut model = Model {
        predictor: cfg.predictor,
        yields: cfg.yields,
        yield_threshold: threshold,
        encoder: abs.encoder,
        space: ex.space.clone(),
        delays: ex.delays.clone(),
        core,
        answer: None,
        golden: Vec::new(),
    };
    let mut metrics = metrics;
    progress(Progress::Stage("fitting the answer model"));
    let (answer, answer_report) =
        super::answer_fit::answer_stage(&utterances, &ex, &model, &rows, &val_idx)?;
    model.answer = answer;
    super::answer_wordings::answer_wordings(&utterances, &ex, &mut model, &cfg.vocabulary);
    metrics.extend(answer_report);
    metrics.extend(abs.report);
    bundle(&utterances, cfg, model, &rows, ex.examples.len(), metrics)
}

/// What the abstraction stage makes of the records.
struct Abstraction {
    encoder: Encoder,
    clusters: Vec<SpeechCluster>,
    /// Speech cluster of each clerk utterance, by (session, action).
    cluster_of: BTreeMap<(usize, usize), u32>,
    /// What the clustering made of the clerk's speech, for the manifest.
    report: BTreeMap<String, f64>,
}

/// Stage 1: the customer, clerk and keyword text models, and the clusters
/// of clerk utterances with their typical utterances.
fn abstraction(
    utterances: &Utterances,
    cfg: &FitConfig,
    rng: &mut ChaCha8Rng,
    progress: &mut dyn FnMut(Progress),
) -> Result<Abstraction, PredictError> {
    progress(Progress::Stage("fitting text models"));
    let (customer, clerk) = (utterances.customer(), utterances.clerk());
    let clerk_refs = &utterances.clerk_refs;
    if customer.is_empty() || clerk.is_empty() {
        return Err(PredictError::NoData(format!(
            "{} customer and {} clerk utterances",
            customer.len(),
            clerk.len()
        )));
    }
    let customer_text = TextModel::fit(&customer, &cfg.customer_text, rng)?;
    let clerk_text = TextModel::fit(&clerk, &cfg.clerk_text, rng)?;
    let all: Vec<&str> = customer.iter().chain(&clerk).copied().collect();
    let keywords = KeywordModel::fit(&all, &cfg.keywords, rng)?;

    progress(Progress::Stage("clustering clerk utterances"));
    // One vector per distinct text (ASR text repeats a lot), shared by
    // its occurrences: at a fleet's 200,000 utterances the vectors are
    // the clustering's largest input.
    let mut distinct: std::collections::HashMap<&str, usize> = Default::default();
    let mut table: Vec<Vec<f32>> = Vec::new();
    let of: Vec<usize> = clerk
        .iter()
        .map(|&t| {
            *distinct.entry(t).or_insert_with(|| {
                let mut v = clerk_text.embed(t);
                v.extend(keywords.vector(t));
                table.push(v);
                table.len() - 1
            })
        })
        .collect();
    drop(distinct);
    let vectors: Vec<&[f32]> = of.iter().map(|&k| table[k].as_slice()).collect();
    let clustering = cluster_utterances(&clerk, &vectors, &cfg.cluster, rng)?;
    drop(vectors);
    drop(table);
    let clusters: Vec<SpeechCluster> = clustering
        .clusters
        .iter()
        .map(|c| {
            let (si, ai) = clerk_refs[c.typical];
            SpeechCluster {
                typical: clerk[c.typical].to_owned(),
                source: SourceRef {
                    session: utterances.session_ids[si].clone(),
                    index: ai,
                },
                size: c.members.len(),
                coherence: c.coherence,
                speakable: c.speakable,
                centroid: Vec::new(),
                on_customer: None,
                on_yield: None,
                fact: false,
                by_product: Vec::new(),
                answers: Vec::new(),
                opens: 1.0,
                closes: 0.0,
            }
        })
        .collect();
    let mut clusters = clusters;
    for (k, c) in clusters.iter_mut().zip(&clustering.centroids) {
        k.centroid = c.clone();
    }
    let cluster_of = clerk_refs
        .iter()
        .zip(&clustering.labels)
        .map(|(&r, &l)| (r, l as u32))
        .collect();
    let encoder = Encoder::new(
        utterances.landmarks.clone(),
        customer_text,
        clerk_text,
        keywords,
    )
    // The nearest-neighbour baseline matches raw vectors: a multi-hot
    // memory would outweigh the utterance in its distance (measured: 19
    // points lost in table 3.1), so it goes without.
    .with_memory(if cfg.predictor == PredictorKind::Nn {
        0
    } else {
        clusters.len()
    });
    let n = clerk.len() as f64;
    let report = BTreeMap::from([
        ("clusters".to_owned(), clusters.len() as f64),
        (
            "speakable_clusters".to_owned(),
            clusters.iter().filter(|c| c.speakable).count() as f64,
        ),
        ("clerk_utterances".to_owned(), n),
        ("attached_share".to_owned(), clustering.attached as f64 / n),
        ("silent_share".to_owned(), clustering.silent_share()),
    ]);
    Ok(Abstraction {
        encoder,
        clusters,
        cluster_of,
        report,
    })
}

/// What the examples stage makes: the decision points and their classes.
pub(super) struct Examples {
    pub(super) sets: Vec<(Vec<Step>, Vec<DecisionPoint>)>,
    pub(super) examples: Vec<Example>,
    pub(super) space: ActionSpace,
    pub(super) labels: Vec<u32>,
    pub(super) delays: DelayTable,
}

/// What training gives: the core, what training measured, and the
/// decision points it held out (none for naive Bayes and the neighbour).
type Trained = (Core, BTreeMap<String, f64>, Vec<usize>);

/// Stage 4: the predictor proper, and what training measured.
fn train(
    utterances: &Utterances,
    cfg: &FitConfig,
    ex: &Examples,
    encoder: &Encoder,
    rows: &StepRows,
    rng: &mut ChaCha8Rng,
    progress: &mut dyn FnMut(Progress),
) -> Result<Trained, PredictError> {
    let mut val_idx = Vec::new();
    let dim = encoder.dim();
    let steps = cfg.predictor.steps();
    let classes = ex.space.classes();
    let mut metrics = BTreeMap::new();
    let core = match cfg.predictor {
        PredictorKind::Nb1 | PredictorKind::Nb3 => {
            let mut nb = cfg.nb.clone();
            nb.groups = groups(encoder, steps);
            Core::Bayes(NaiveBayes::fit(
                &rows.dense(),
                steps * dim,
                &ex.labels,
                classes,
                &nb,
            )?)
        }
        PredictorKind::Dnn1 | PredictorKind::Dnn3 | PredictorKind::Dnn3Am => {
            let arch = match cfg.predictor {
                PredictorKind::Dnn1 => Arch::Dnn1,
                PredictorKind::Dnn3 => Arch::Dnn3,
                _ => Arch::Dnn3Am,
            };
            let mut net = Net::new(arch, dim, steps, classes, &cfg.net, rng)?;
            let mut tc = cfg.train.clone();
            tc.seed = cfg.seed;
            // The rows are written batch by batch from the compact steps,
            // validated by visit (see `nn::Dataset::groups`).
            let report = nn::train_on(&mut net, rows, &tc, &mut |r| progress(Progress::Epoch(r)))?;
            metrics.insert("epochs".into(), report.epochs.len() as f64);
            metrics.insert("best_epoch".into(), report.best_epoch as f64);
            let best = report.epochs.iter().find(|e| e.epoch == report.best_epoch);
            if let Some(acc) = best.and_then(|e| e.val_accuracy) {
                metrics.insert("val_accuracy".into(), acc as f64);
            }
            val_idx = report.val_idx;
            Core::Onnx(nn::onnx::export(&net))
        }
        PredictorKind::Nn => {
            let responses = ex
                .examples
                .iter()
                .map(|e| knn_response(utterances, e))
                .collect();
            Core::Knn {
                tree: KdTree::build(&rows.dense(), dim),
                responses,
            }
        }
        PredictorKind::Retrieval => {
            let responses = ex
                .examples
                .iter()
                .map(|e| knn_response(utterances, e))
                .collect();
            Core::Retrieval(super::Retrieval::fit(
                &rows.dense(),
                dim,
                encoder,
                responses,
            ))
        }
    };
    Ok((core, metrics, val_idx))
}

/// Stage 5: golden inputs, the manifest, and the content-hashed bytes.
fn bundle(
    utterances: &Utterances,
    cfg: &FitConfig,
    mut model: Model,
    rows: &StepRows,
    decision_points: usize,
    mut metrics: BTreeMap<String, f64>,
) -> Result<(Manifest, Vec<u8>), PredictError> {
    model.golden = golden(&model, rows)?;
    let stores = utterances.stores.clone();
    metrics.insert("yield_threshold".into(), model.yield_threshold);
    let manifest = Manifest {
        version: cfg.version.clone(),
        predictor: cfg.predictor.as_str().to_owned(),
        body_schema: super::BODY_SCHEMA,
        body_sha256: String::new(),
        body_len: 0,
        sessions: utterances.sessions(),
        stores,
        decision_points,
        classes: model.space.classes(),
        seed: cfg.seed,
        metrics,
        run: None,
        data_sha256: None,
    };
    let bytes = bundle::encode(&manifest, &model.to_body());
    let manifest = bundle::manifest(&bytes)?;
    Ok((manifest, bytes))
}

/// One weight per slot of eq. 2.4.2: each step's utterance, keywords,
/// both spatial states, formation, target formation and flags are one
/// feature each.
fn groups(encoder: &Encoder, steps: usize) -> Vec<std::ops::Range<usize>> {
    let dim = encoder.dim();
    let l = encoder.landmarks().len();
    let kinds = FormationKind::ALL.len();
    let widths = [
        encoder.customer_text().dim(),
        encoder.clerk_text().dim(),
        encoder.keywords().dim(),
        3 * l,
        3 * l,
        kinds + l,
        kinds + l,
    ];
    let mut out = Vec::new();
    for s in 0..steps {
        let mut o = s * dim;
        for w in widths {
            out.push(o..o + w);
            o += w;
        }
        // The flags that say what the step is, then the session memory.
        let memory = encoder.memory_width();
        out.push(o..(s + 1) * dim - memory);
        if memory > 0 {
            out.push((s + 1) * dim - memory..(s + 1) * dim);
        }
    }
    out
}

/// What the neighbour baselines answer with at a decision point: the
/// clerk's first words of the response, where they were said, and the
/// formation the response ends in (the example's target).
fn knn_response(utterances: &Utterances, e: &Example) -> KnnResponse {
    let si = e.session;
    match e.dp.response {
        Response::NoAction => KnnResponse {
            text: None,
            source: None,
            target: None,
            delay: 0.0,
        },
        Response::Clerk { first, last, .. } => {
            let spoken = (first..=last).find(|&i| utterances.speech(si, i).is_some());
            KnnResponse {
                text: spoken.and_then(|i| utterances.speech(si, i).map(str::to_owned)),
                source: spoken.map(|i| SourceRef {
                    session: utterances.session_ids[si].clone(),
                    index: i,
                }),
                target: e.action.as_ref().map(|a| a.target.clone()),
                delay: e.delay,
            }
        }
    }
}

/// Up to eight training inputs with the probabilities this build's runtime
/// gives them; the edge checks its runtime against them on load.
fn golden(model: &Model, rows: &StepRows) -> Result<Vec<Golden>, PredictError> {
    if matches!(model.core, Core::Knn { .. } | Core::Retrieval(_)) {
        return Ok(Vec::new());
    }
    let rt = Runtime::from_model(model.clone())?;
    let n = rows.len();
    let pick: Vec<usize> = (0..8.min(n)).map(|k| k * n / 8.min(n).max(1)).collect();
    pick.into_iter()
        .map(|i| {
            let mut xi = vec![0f32; rows.width()];
            rows.row(i, &mut xi);
            let (probs, _) = rt.probabilities(&xi)?;
            Ok(Golden { x: xi, probs })
        })
        .collect()
}
