//! Wording: the phrase templates customers and clerks speak, filled from the
//! catalog. Many phrasings per meaning, fillers and fragments, so a learner
//! must generalize and an interpreter must work from overlap, not equality.

mod clerk;
mod customer;

pub use clerk::{CLERK_TEMPLATES, Style, clerk_text};
pub use customer::customer_text;

use rand::Rng;

pub(crate) fn pick<'a, R: Rng + ?Sized>(rng: &mut R, v: &[&'a str]) -> &'a str {
    v[rng.random_range(0..v.len())]
}

/// The words people use for a feature.
pub fn aliases(feature: &str) -> &'static [&'static str] {
    match feature {
        "price" => &["price", "cost"],
        "weight" => &["weight"],
        "colors" => &["colors", "color"],
        "battery" => &["battery life", "battery"],
        "optical_zoom" => &["zoom", "optical zoom"],
        "megapixels" => &["resolution", "megapixels"],
        "sensor_size" => &["sensor size", "sensor"],
        "iso" => &["ISO", "low light performance"],
        "lens" => &["lens"],
        "screen" => &["screen", "LCD"],
        "wifi" => &["wifi", "wireless"],
        "storage" => &["storage", "memory"],
        "video" => &["video", "video recording"],
        _ => &["features"],
    }
}

/// Fills `{key}` slots.
pub(crate) fn fill(template: &str, slots: &[(&str, &str)]) -> String {
    let mut s = template.to_owned();
    for (k, v) in slots {
        s = s.replace(&format!("{{{k}}}"), v);
    }
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Lowercase words without punctuation: the form every utterance takes.
pub fn words(text: &str) -> Vec<String> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '\''))
        .filter(|w| !w.is_empty())
        .map(str::to_lowercase)
        .collect()
}

/// Spoken-style text: lowercase, no punctuation, like a recognizer's output.
pub(crate) fn spoken(text: &str) -> String {
    words(text).join(" ")
}
