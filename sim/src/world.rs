//! The shop floor: where people stand at each landmark and which
//! formation two people are in, by the record spec's rules.

use hri_shared::config::{LandmarkKind, StoreLayout};
use hri_shared::record::{Formation, FormationKind};
use rand::Rng;

use crate::walk::{Pose, Walker};

/// The landmark ids every layout has (the record spec reserves them).
pub use hri_shared::config::{DOOR, SERVICE_COUNTER};

/// Who stands where at a landmark: the customer at it, the clerk beside.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// In front of a counter, near a display's own point.
    Customer,
    /// Behind a counter, beside a display (0.7 m to its side).
    Clerk,
}

/// Whether landmark `id` is a product display (an unknown id is not).
pub fn is_display(store: &StoreLayout, id: &str) -> bool {
    store
        .landmark(id)
        .is_some_and(|l| l.kind == LandmarkKind::Display)
}

/// The standing point and facing of `role` at landmark `id`.
pub fn stand_point<R: Rng + ?Sized>(
    store: &StoreLayout,
    id: &str,
    role: Role,
    rng: &mut R,
) -> ((f64, f64), Option<f64>) {
    let Some(l) = store.landmark(id) else {
        return ((store.size.width / 2.0, store.size.depth / 2.0), None);
    };
    let f = l.facing.unwrap_or(0.0);
    let (mut x, mut y) = (l.x, l.y);
    match (role, l.kind) {
        // At the counter the clerk stands behind it, the customer in front.
        (Role::Customer, LandmarkKind::Counter) => {
            x -= 0.8 * f.cos();
            y -= 0.8 * f.sin();
        }
        (Role::Clerk, LandmarkKind::Counter) => {}
        (Role::Clerk, _) => {
            x += 0.7 * (f + std::f64::consts::FRAC_PI_2).cos();
            y += 0.7 * (f + std::f64::consts::FRAC_PI_2).sin();
        }
        (Role::Customer, _) => {
            x += rng.random_range(-0.1..0.1);
            y += rng.random_range(-0.1..0.1);
        }
    }
    let x = x.clamp(0.1, store.size.width - 0.1);
    let y = y.clamp(0.1, store.size.depth - 0.1);
    ((x, y), l.facing)
}

/// The landmark nearest to a point.
pub fn nearest_landmark<'a>(store: &'a StoreLayout, p: &Pose) -> &'a str {
    store
        .landmarks
        .iter()
        .min_by(|a, b| {
            let da = (a.x - p.x).hypot(a.y - p.y);
            let db = (b.x - p.x).hypot(b.y - p.y);
            da.partial_cmp(&db).unwrap_or(std::cmp::Ordering::Equal)
        })
        .map(|l| l.id.as_str())
        .unwrap_or(SERVICE_COUNTER)
}

/// The current formation: present_object when both stand at the same
/// product, waiting when the clerk is at the counter and the customer not,
/// face_to_face within 1.5 m elsewhere.
pub fn formation(store: &StoreLayout, customer: &Walker, clerk: &Walker) -> Formation {
    let c_at = (!customer.is_moving()).then_some(customer.last.as_str());
    let k_at = (!clerk.is_moving()).then_some(clerk.last.as_str());
    formation_of(store, c_at, k_at, customer.pose.dist(clerk.pose))
}

/// The formation reached when the clerk's (and customer's) walks end.
pub fn target_formation(store: &StoreLayout, customer: &Walker, clerk: &Walker) -> Formation {
    if !clerk.is_moving() {
        return formation(store, customer, clerk);
    }
    let (c, k) = (customer.destination(), clerk.destination());
    let d = if c == k { 0.7 } else { 10.0 };
    formation_of(store, Some(c), Some(k), d)
}

fn formation_of(store: &StoreLayout, c_at: Option<&str>, k_at: Option<&str>, d: f64) -> Formation {
    if let (Some(c), Some(k)) = (c_at, k_at)
        && c == k
        && is_display(store, c)
    {
        return Formation::present(c);
    }
    if k_at == Some(SERVICE_COUNTER) && c_at != Some(SERVICE_COUNTER) {
        return Formation::of(FormationKind::Waiting);
    }
    let at_product =
        c_at.is_some_and(|c| is_display(store, c)) && k_at.is_some_and(|k| is_display(store, k));
    if d < 1.5 && !at_product {
        return Formation::of(FormationKind::FaceToFace);
    }
    Formation::none()
}
