//! The store as the brain needs it: landmarks in the motion module's
//! types and the products it may point at.

use hri_policies::motion::{Landmark, LandmarkKind, Point};
use hri_shared::config::StoreLayout;

/// A product on display, with the words that name it in an utterance.
#[derive(Debug, Clone, PartialEq)]
pub struct Product {
    /// The catalog id.
    pub id: String,
    /// How the robot names it when pointing ("Nikon").
    pub label: String,
    /// Lower-case words of its names, to find it mentioned in an utterance.
    pub words: Vec<String>,
    /// Where it is displayed (its landmark), store frame, m.
    pub pos: Point,
}

/// The store as the brain sees it, built once per layout.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct World {
    /// Every landmark of the layout, in the motion module's types.
    pub landmarks: Vec<Landmark>,
    /// Products on display (a product without a landmark is left out: it cannot be pointed at).
    pub products: Vec<Product>,
    /// The floor's width and depth, m; `None` leaves goals unclamped.
    pub size: Option<(f64, f64)>,
}

/// How far from a wall the robot's goals stay, m (about its radius).
pub const WALL_MARGIN: f64 = 0.3;

/// Lower-case alphanumeric words.
pub fn words(text: &str) -> Vec<String> {
    text.split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect()
}

impl World {
    /// The world of a store layout.
    pub fn from_store(store: &StoreLayout) -> Self {
        let landmarks: Vec<Landmark> = hri_policies::abstraction::landmarks_of(store);
        let products = store
            .catalog
            .products
            .iter()
            .filter_map(|p| {
                let l = landmarks
                    .iter()
                    .find(|l| l.id == p.id && l.kind == LandmarkKind::Display)?;
                let mut w: Vec<String> = words(&p.spoken)
                    .into_iter()
                    .filter(|w| w != "the" && w != "a")
                    .collect();
                w.push(p.id.to_lowercase());
                w.sort();
                w.dedup();
                let label = p.name.split_whitespace().next().unwrap_or(&p.id).to_owned();
                Some(Product {
                    id: p.id.clone(),
                    label,
                    words: w,
                    pos: l.pos,
                })
            })
            .collect();
        Self {
            landmarks,
            products,
            size: Some((store.size.width, store.size.depth)),
        }
    }

    /// `p` moved inside the floor, [`WALL_MARGIN`] from the walls: a
    /// proxemics goal beside a display on a wall can fall outside.
    pub fn inside(&self, p: Point) -> Point {
        match self.size {
            Some((w, d)) if w > 2.0 * WALL_MARGIN && d > 2.0 * WALL_MARGIN => Point::new(
                p.x.clamp(WALL_MARGIN, w - WALL_MARGIN),
                p.y.clamp(WALL_MARGIN, d - WALL_MARGIN),
            ),
            _ => p,
        }
    }

    /// The first product an utterance names.
    pub fn product_in(&self, text: &str) -> Option<&Product> {
        words(text)
            .iter()
            .find_map(|w| self.products.iter().find(|p| p.words.contains(w)))
    }
}
