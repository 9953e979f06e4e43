//! A store layout: the floor plan of one shop (its size, door, counter,
//! product displays and named areas) and the catalog it sells.
//!
//! Records name landmarks by id only, so a model trained in one store can
//! serve another whose displays stand elsewhere.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Catalog, ConfigError, check_ids, read_toml};

/// The landmark id the record spec reserves for the clerk's counter.
pub const SERVICE_COUNTER: &str = "service_counter";
/// The landmark id every layout must give its entrance.
pub const DOOR: &str = "door";

/// What a landmark is; formations and the simulator need the kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LandmarkKind {
    /// The entrance (`door`).
    Door,
    /// The service counter (`service_counter`).
    Counter,
    /// A product display; its id is the product's catalog id.
    Display,
    /// Any other named area ("middle", "window").
    Area,
}

/// A named place of a store (`[[landmark]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Landmark {
    /// snake_case, unique in the layout; a display's id is its product's.
    pub id: String,
    /// Door, counter, display or area.
    pub kind: LandmarkKind,
    /// Metres, in the store's map frame.
    pub x: f64,
    /// Metres, in the store's map frame.
    pub y: f64,
    /// Direction (radians) a person standing here faces, e.g. towards the
    /// display; `None` where it does not matter.
    #[serde(default)]
    pub facing: Option<f64>,
}

/// A store's floor: the map frame spans `0..width` x `0..depth`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Size {
    /// Metres along x, positive.
    pub width: f64,
    /// Metres along y, positive.
    pub depth: f64,
}

/// A store file (`configs/stores/<store>.toml`) with its catalog loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct StoreLayout {
    /// The store id, one key chunk.
    pub store: String,
    /// A human name.
    pub name: String,
    /// The floor's extent.
    pub size: Size,
    /// Every landmark, in file order.
    pub landmarks: Vec<Landmark>,
    /// The catalog the file names.
    pub catalog: Catalog,
    /// The file the catalog came from, resolved against the layout's folder.
    pub catalog_path: PathBuf,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LayoutFile {
    store: String,
    name: String,
    catalog: PathBuf,
    size: Size,
    #[serde(rename = "landmark")]
    landmarks: Vec<Landmark>,
    /// The agent's settings, read by [`super::EdgeConfig::load`].
    #[serde(default, rename = "edge")]
    _edge: Option<toml::Table>,
}

impl StoreLayout {
    /// Loads a layout and the catalog it names (relative to the layout file).
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let f: LayoutFile = read_toml(path)?;
        let catalog_path = path.parent().unwrap_or(Path::new(".")).join(&f.catalog);
        let catalog = Catalog::load(&catalog_path)?;
        let layout = StoreLayout {
            store: f.store,
            name: f.name,
            size: f.size,
            landmarks: f.landmarks,
            catalog,
            catalog_path,
        };
        layout.check(path)?;
        Ok(layout)
    }

    /// The landmark with this id.
    pub fn landmark(&self, id: &str) -> Option<&Landmark> {
        self.landmarks.iter().find(|l| l.id == id)
    }

    /// The landmark ids, in file order: the `landmarks` of a record header.
    pub fn landmark_ids(&self) -> Vec<String> {
        self.landmarks.iter().map(|l| l.id.clone()).collect()
    }

    /// The product displays, in file order.
    pub fn displays(&self) -> impl Iterator<Item = &Landmark> {
        self.landmarks
            .iter()
            .filter(|l| l.kind == LandmarkKind::Display)
    }

    fn check(&self, path: &Path) -> Result<(), ConfigError> {
        crate::ids::check_chunk("store", &self.store)
            .map_err(|e| ConfigError::invalid(path, "store", e.to_string()))?;
        let Size { width, depth } = self.size;
        if !(width.is_finite() && depth.is_finite() && width > 0.0 && depth > 0.0) {
            return Err(ConfigError::invalid(
                path,
                "size",
                format!("expected positive width and depth in metres, found {width} x {depth}"),
            ));
        }
        check_ids(
            path,
            "landmark",
            "landmark",
            self.landmarks.iter().map(|l| l.id.as_str()),
        )?;
        for (i, l) in self.landmarks.iter().enumerate() {
            let inside = (0.0..=width).contains(&l.x) && (0.0..=depth).contains(&l.y);
            if !inside {
                return Err(ConfigError::invalid(
                    path,
                    format!("landmark[{i}]"),
                    format!(
                        "{:?} at ({}, {}) is outside the store (0..{width}, 0..{depth})",
                        l.id, l.x, l.y
                    ),
                ));
            }
            if l.facing.is_some_and(|f| !f.is_finite()) {
                return Err(ConfigError::invalid(
                    path,
                    format!("landmark[{i}].facing"),
                    "expected a finite angle in radians",
                ));
            }
            if l.kind == LandmarkKind::Display && self.catalog.product(&l.id).is_none() {
                return Err(ConfigError::invalid(
                    path,
                    format!("landmark[{i}].id"),
                    format!(
                        "display {:?} is not a product of {}",
                        l.id,
                        self.catalog_path.display()
                    ),
                ));
            }
        }
        for (id, kind) in [
            (DOOR, LandmarkKind::Door),
            (SERVICE_COUNTER, LandmarkKind::Counter),
        ] {
            if !self.landmarks.iter().any(|l| l.id == id && l.kind == kind) {
                return Err(ConfigError::invalid(
                    path,
                    "landmark",
                    format!("expected a landmark {id:?} of kind {kind:?}"),
                ));
            }
        }
        if let Some(p) = self
            .catalog
            .products
            .iter()
            .find(|p| self.landmark(&p.id).is_none())
        {
            return Err(ConfigError::invalid(
                path,
                "landmark",
                format!(
                    "product {:?} of the catalog has no display in this store",
                    p.id
                ),
            ));
        }
        Ok(())
    }
}
