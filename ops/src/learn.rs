//! What `hri train` and `hri eval` share: reading a folder of records and
//! turning command-line choices into a fit configuration.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use hri_policies::bayes::ScaleCriterion;
use hri_policies::nn::Dropout;
use hri_policies::predict::{FitConfig, PredictorKind, Progress};
use hri_policies::text::Dim;
use hri_shared::record::{self, Session, Source};
use indicatif::{ProgressBar, ProgressStyle};

/// A predictor as a closed set of choices, so `--help` and the shell
/// completions list them.
#[derive(Clone, Copy)]
pub struct Predictor(pub PredictorKind);

const PREDICTORS: [Predictor; 7] = [
    Predictor(PredictorKind::ALL[0]),
    Predictor(PredictorKind::ALL[1]),
    Predictor(PredictorKind::ALL[2]),
    Predictor(PredictorKind::ALL[3]),
    Predictor(PredictorKind::ALL[4]),
    Predictor(PredictorKind::ALL[5]),
    Predictor(PredictorKind::ALL[6]),
];

impl clap::ValueEnum for Predictor {
    fn value_variants<'a>() -> &'a [Self] {
        &PREDICTORS
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.as_str()))
    }
}

/// Options of the abstraction and the predictor.
#[derive(Args, Clone)]
pub struct FitArgs {
    #[arg(long, value_enum, default_value = "dnn-3-am")]
    pub predictor: Predictor,
    /// Train on customer-clerk pairs (ch. 2) instead of deriving yields (ch. 3).
    #[arg(long)]
    pub no_yield: bool,
    /// LSA dimensions of customer and clerk speech (ch. 3 used 1000; the
    /// default is the held-out criterion's pick, docs/method.md).
    #[arg(long, default_value_t = 100)]
    pub lsa_dim: usize,
    #[arg(long, default_value_t = 200)]
    pub max_epochs: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The version name written into the bundle's manifest.
    #[arg(long, default_value = "dev")]
    pub version: String,
    /// What chooses naive Bayes's evidence scale on held-out visits:
    /// act-rate (act as often as the clerks), balanced (tell acting from
    /// waiting best) or exact (exact-class accuracy, the first criterion,
    /// which idles).
    #[arg(long, value_enum, default_value = "act-rate")]
    pub nb_criterion: NbCriterion,
    /// Validate the nets on single decision points of the training visits
    /// (the first way) rather than on whole held-out visits.
    #[arg(long)]
    pub val_by_point: bool,
    /// Train the nets with dropout (0.2 of the inputs, 0.5 of the hidden
    /// units). Off by default: on table 3.1 (5 splits) it moved every net
    /// by under a point and doubled the epochs.
    #[arg(long)]
    pub dropout: bool,
}

/// [`ScaleCriterion`] as a command-line choice.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum NbCriterion {
    ActRate,
    Balanced,
    Exact,
}

impl FitArgs {
    pub fn config(&self) -> Result<FitConfig> {
        let mut cfg = FitConfig::new(self.predictor.0);
        cfg.yields = !self.no_yield;
        cfg.customer_text.dim = Dim::Fixed(self.lsa_dim);
        cfg.clerk_text.dim = Dim::Fixed(self.lsa_dim);
        cfg.train.max_epochs = self.max_epochs;
        cfg.seed = self.seed;
        cfg.version = self.version.clone();
        cfg.train.val_by_group = !self.val_by_point;
        if self.dropout {
            cfg.train.dropout = Dropout::STANDARD;
        }
        cfg.nb.criterion = match self.nb_criterion {
            NbCriterion::ActRate => ScaleCriterion::ActRate,
            NbCriterion::Balanced => ScaleCriterion::Balanced,
            NbCriterion::Exact => ScaleCriterion::Exact,
        };
        Ok(cfg)
    }
}

/// The words of a catalog's product names, spoken names, feature names
/// and need adjectives (lower case, unique, stop words left out): the names
/// a recognizer confuses, the vocabulary a wording is checked against
/// (values such as "about 235 shots" would make common words names). A missing file gives no vocabulary (and a note), so `hri
/// train` also runs outside a checkout.
pub fn catalog_vocabulary(path: &std::path::Path) -> Result<Vec<String>> {
    if !path.exists() {
        eprintln!(
            "no catalog at {}: wordings are not checked against one",
            path.display()
        );
        return Ok(Vec::new());
    }
    let c = hri_shared::config::Catalog::load(path)?;
    let mut texts: Vec<&str> = Vec::new();
    for f in &c.features {
        texts.push(&f.name);
        texts.extend(f.need.as_deref());
    }
    for p in &c.products {
        texts.extend([p.name.as_str(), p.spoken.as_str()]);
    }
    let mut words: Vec<String> = texts
        .iter()
        .flat_map(|t| hri_policies::text::tokens(t))
        .filter(|w| !hri_policies::text::is_stop_word(w))
        .collect();
    words.sort();
    words.dedup();
    Ok(words)
}

/// Reads every valid record below `paths`. Invalid files are reported and
/// skipped; with `human_only`, human-robot sessions are left out (a robot
/// must not silently learn from itself).
pub fn load_sessions(paths: &[PathBuf], human_only: bool) -> Result<Vec<Session>> {
    let mut out = Vec::new();
    let mut bad = 0;
    for (_, r) in record::read_sessions(paths)? {
        match r {
            Ok(s) if human_only && s.header.source != Source::HumanHuman => {}
            Ok(s) => out.push(s),
            Err(e) => {
                bad += 1;
                eprintln!("skipped: {e}");
            }
        }
    }
    if bad > 0 {
        eprintln!("{bad} invalid record file(s) skipped (see `hri records validate`)");
    }
    if out.is_empty() {
        bail!(
            "no usable sessions in {}",
            paths
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(out)
}

/// A progress display for fitting: stages as messages, epochs as a bar
/// with loss and validation accuracy.
pub struct FitProgress {
    bar: ProgressBar,
}

impl FitProgress {
    pub fn new(prefix: &str) -> Self {
        let bar = ProgressBar::new(1);
        let style = ProgressStyle::with_template("{prefix:>9} {bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        bar.set_prefix(prefix.to_owned());
        Self { bar }
    }

    pub fn update(&self, p: Progress) {
        match p {
            Progress::Stage(s) => self.bar.set_message(s.to_owned()),
            Progress::Epoch(e) => {
                self.bar.set_length(e.max_epochs as u64);
                self.bar.set_position(e.epoch as u64);
                let val = match (e.val_loss, e.val_accuracy) {
                    (Some(l), Some(a)) => format!(" val loss {l:.3} acc {:.1} %", 100.0 * a),
                    _ => String::new(),
                };
                self.bar
                    .set_message(format!("epoch {} loss {:.3}{val}", e.epoch, e.train_loss));
            }
        }
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
