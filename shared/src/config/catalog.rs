//! The product catalog: the cameras every store sells and the features a
//! customer can ask about, shared by all stores so that records from
//! different shops speak of the same products.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::domain::Domain;
use super::{ConfigError, check_ids, read_toml};

/// Fewer features than this leave too little to talk about for the
/// customer and clerk models.
pub const MIN_FEATURES: usize = 10;

/// Which direction of a numeric feature is better, for comparisons such as
/// "which one is lighter".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Better {
    /// Smaller values are better (price, weight).
    Lower,
    /// Larger values are better (battery life).
    Higher,
}

/// A feature a customer can ask about.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureDef {
    /// snake_case id, unique in the catalog.
    pub id: String,
    /// How people call it ("optical zoom").
    pub name: String,
    /// Numeric features compare; `None` for descriptive ones like colors.
    #[serde(default)]
    pub better: Option<Better>,
    /// The adjective a customer uses when this feature matters
    /// ("cheap", "light"), if there is one.
    #[serde(default)]
    pub need: Option<String>,
    /// How people speak of it, beyond `name` and `need` (the simulator's
    /// camera words for this id when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub words: Option<FeatureWords>,
}

/// The words of one feature in speech.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureWords {
    /// Names, plain first, technical last ("battery", "battery life").
    #[serde(default)]
    pub names: Vec<String>,
    /// What a customer wants when this is the need ("light", "easy to carry").
    #[serde(default)]
    pub needs: Vec<String>,
    /// Verbs a clerk states the value with ("weighs", "comes in at").
    #[serde(default)]
    pub verbs: Vec<String>,
    /// A novice's question without the feature's name.
    #[serde(default)]
    pub questions: Vec<String>,
    /// Further words that give the feature away in speech.
    #[serde(default)]
    pub cues: Vec<String>,
}

/// A product's value of one feature.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureValue {
    /// What a clerk says ("304 grams").
    pub text: String,
    /// The number that compares, for features with a `better` direction.
    #[serde(default)]
    pub value: Option<f64>,
}

/// A product every store sells (`[[product]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Product {
    /// snake_case id, unique; also the id of its display landmark.
    pub id: String,
    /// The full name.
    pub name: String,
    /// The short name used in speech ("the canon").
    pub spoken: String,
    /// Its value of every declared feature, by feature id, and no other.
    pub features: BTreeMap<String, FeatureValue>,
}

/// `configs/catalog.toml`: the products and features shared by all stores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Catalog {
    /// `[[feature]]`, at least `MIN_FEATURES` (10).
    #[serde(rename = "feature")]
    pub features: Vec<FeatureDef>,
    /// `[[product]]`, at least one.
    #[serde(rename = "product")]
    pub products: Vec<Product>,
    /// `[domain]`: the kind of shop (absent: the camera shop's words).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub domain: Option<Domain>,
}

impl Catalog {
    /// Reads `path` and runs [`Catalog::check`].
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let c: Catalog = read_toml(path)?;
        c.check(path)?;
        Ok(c)
    }

    /// The product with this id.
    pub fn product(&self, id: &str) -> Option<&Product> {
        self.products.iter().find(|p| p.id == id)
    }

    /// The domain's settings (all defaults without a `[domain]` table).
    pub fn domain(&self) -> &Domain {
        static NONE: std::sync::OnceLock<Domain> = std::sync::OnceLock::new();
        self.domain
            .as_ref()
            .unwrap_or_else(|| NONE.get_or_init(Domain::default))
    }

    /// The feature with this id.
    pub fn feature(&self, id: &str) -> Option<&FeatureDef> {
        self.features.iter().find(|f| f.id == id)
    }

    /// Every product defines every declared feature and nothing else, so
    /// any question about any product has an answer.
    pub fn check(&self, path: &Path) -> Result<(), ConfigError> {
        check_ids(
            path,
            "feature",
            "feature",
            self.features.iter().map(|f| f.id.as_str()),
        )?;
        check_ids(
            path,
            "product",
            "product",
            self.products.iter().map(|p| p.id.as_str()),
        )?;
        if self.features.len() < MIN_FEATURES {
            return Err(ConfigError::invalid(
                path,
                "feature",
                format!(
                    "expected at least {MIN_FEATURES} features, found {}",
                    self.features.len()
                ),
            ));
        }
        if self.products.is_empty() {
            return Err(ConfigError::invalid(
                path,
                "product",
                "expected at least one product",
            ));
        }
        for (i, p) in self.products.iter().enumerate() {
            for f in &self.features {
                let Some(v) = p.features.get(&f.id) else {
                    return Err(ConfigError::invalid(
                        path,
                        format!("product[{i}].features"),
                        format!("product {:?} lacks feature {:?}", p.id, f.id),
                    ));
                };
                let key = format!("product[{i}].features.{}", f.id);
                if v.text.trim().is_empty() {
                    return Err(ConfigError::invalid(
                        path,
                        key,
                        "expected the spoken value, found an empty text",
                    ));
                }
                match (f.better, v.value) {
                    (Some(_), None) => {
                        return Err(ConfigError::invalid(
                            path,
                            key,
                            "a comparable feature expects a numeric `value`",
                        ));
                    }
                    (_, Some(x)) if !x.is_finite() => {
                        return Err(ConfigError::invalid(
                            path,
                            key,
                            format!("expected a finite value, found {x}"),
                        ));
                    }
                    _ => {}
                }
            }
            if let Some(extra) = p.features.keys().find(|k| self.feature(k).is_none()) {
                return Err(ConfigError::invalid(
                    path,
                    format!("product[{i}].features.{extra}"),
                    format!("feature {extra:?} is not declared in a [[feature]] table"),
                ));
            }
        }
        Ok(())
    }
}
