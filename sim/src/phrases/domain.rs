//! The catalog's `[domain]` in the phrase templates: a set of templates or
//! a pool of open-class words the domain gives replaces the simulator's
//! own (the camera shop's), and the domain's noun replaces "camera". A
//! catalog without `[domain]` gets the camera shop's sets unchanged, so
//! its seeds give the same bytes as before domains existed.

use hri_shared::config::Catalog;

/// The template set `name` of the catalog's domain, else `default`.
pub(crate) fn set<'a>(cat: &'a Catalog, name: &str, default: &[&'a str]) -> Vec<&'a str> {
    match cat.domain().templates(name) {
        Some(v) if !v.is_empty() => v.iter().map(String::as_str).collect(),
        _ => default.to_vec(),
    }
}

/// The open-class pool `name` of the catalog's domain, else `default`.
pub(crate) fn pool<'a>(cat: &'a Catalog, name: &str, default: &[&'a str]) -> Vec<&'a str> {
    match cat.domain().words(name) {
        Some(v) if !v.is_empty() => v.iter().map(String::as_str).collect(),
        _ => default.to_vec(),
    }
}

/// Spoken `text` with the camera shop's nouns ("camera", "cameras") said
/// as the domain's.
pub(crate) fn nouns(cat: &Catalog, text: String) -> String {
    let d = cat.domain();
    if d.noun.is_none() && d.nouns.is_none() {
        return text;
    }
    let one = d.noun.as_deref().unwrap_or("camera").to_lowercase();
    let many = d.nouns.as_deref().unwrap_or("cameras").to_lowercase();
    text.split(' ')
        .map(|w| match w {
            "camera" => one.as_str(),
            "cameras" => many.as_str(),
            _ => w,
        })
        .collect::<Vec<_>>()
        .join(" ")
}
