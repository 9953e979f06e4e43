//! What clerks say: at least five phrasings per answer, formal or casual,
//! and long utterances that state two or three facts at once.

use hri_shared::config::{Better, Catalog};
use hri_shared::record::Meaning;
use rand::Rng;

use super::{aliases, fill, pick, spoken};
use crate::meaning::clerk as k;

/// A demonstrator's way of speaking and acting.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    pub id: String,
    /// Acts on yields quickly; a passive clerk waits longer and sometimes not at all.
    pub proactive: bool,
    pub formal: bool,
    /// Chance of adding one or two more facts to a feature statement.
    pub long: f64,
}

impl Style {
    /// The four demonstrators of the simulated shops.
    pub fn demonstrators() -> Vec<Style> {
        let s = |id: &str, proactive, formal, long| Style {
            id: id.to_owned(),
            proactive,
            formal,
            long,
        };
        vec![
            s("sk-1", true, false, 0.5),
            s("sk-2", true, true, 0.3),
            s("sk-3", false, true, 0.1),
            s("sk-4", false, false, 0.2),
        ]
    }
}

/// Templates per clerk intent; slots: {p} spoken product, {name} full name,
/// {v} value, {verb}, {f} feature, {n} need adjective, {o}/{vo} the other
/// camera and its value.
pub const CLERK_TEMPLATES: &[(&str, &[&str])] = &[
    (
        k::GREET,
        &[
            "hello welcome",
            "hi welcome to our shop",
            "good afternoon welcome",
            "hello there welcome in",
            "hi there let me know if you need anything",
        ],
    ),
    (
        k::OFFER_HELP,
        &[
            "hi can I help you",
            "yes how can I help you",
            "are you looking for anything in particular today",
            "hello may I help you with something",
            "hi what can I do for you",
        ],
    ),
    (
        k::FEATURE,
        &[
            "{p} {verb} {v}",
            "this one {verb} {v}",
            "it {verb} {v}",
            "well this camera {verb} {v}",
            "ok so {p} {verb} {v}",
            "the {f} is great it {verb} {v}",
        ],
    ),
    (
        k::COMPARE,
        &[
            "this one has {v} and {o} has {vo}",
            "{o} has {vo} while this one has {v}",
            "compared to {o} this one has {v}",
            "well {o} has {vo} this one {v}",
            "for {f} this has {v} versus {vo} on {o}",
        ],
    ),
    (
        k::ASK_NEED,
        &[
            "what kind of camera are you looking for",
            "what sort of pictures do you take",
            "is there any feature you need",
            "what will you use the camera for",
            "do you have something in mind",
        ],
    ),
    (
        k::CONFIRM_NEED,
        &[
            "so you need something {n}",
            "so you want a camera that is {n} right",
            "ok something {n} then",
            "you are looking for something {n} is that right",
            "so {n} is important for you",
        ],
    ),
    (
        k::INTRODUCE,
        &[
            "this is {name}",
            "let me show you {p} over here",
            "over here we have {name}",
            "please come this way this is {p}",
            "let me introduce {p} it is {name}",
        ],
    ),
    (
        k::INVITE_TRY,
        &[
            "please pick it up and have a try",
            "feel free to try it",
            "go ahead and take a few pictures",
            "you can hold it if you like",
            "please try {p} yourself",
        ],
    ),
    (
        k::LET_BROWSE,
        &[
            "sure take your time",
            "no problem let me know if you need anything",
            "ok please look around",
            "of course I will be at the counter",
            "sure just call me if you need help",
        ],
    ),
    (
        k::FAREWELL,
        &[
            "thank you for coming",
            "no problem have a nice day",
            "you're welcome come again",
            "thanks for visiting",
            "sure no problem bye",
        ],
    ),
];

fn verb(feature: &str) -> &'static str {
    match feature {
        "price" => "costs",
        "weight" => "weighs",
        "colors" => "comes in",
        "battery" => "lasts",
        "storage" => "holds",
        _ => "has",
    }
}

fn value<'a>(cat: &'a Catalog, p: &str, f: &str) -> &'a str {
    cat.product(p)
        .and_then(|p| p.features.get(f))
        .map(|v| v.text.as_str())
        .unwrap_or("that")
}

/// The clean text a clerk says for `m`, adding `extra` facts about the same
/// camera; `current` is the camera at hand when `m` names none.
pub fn clerk_text<R: Rng + ?Sized>(
    m: &Meaning,
    extra: &[String],
    current: Option<&str>,
    cat: &Catalog,
    style: &Style,
    rng: &mut R,
) -> String {
    let templates = CLERK_TEMPLATES
        .iter()
        .find(|(i, _)| *i == m.intent)
        .map(|(_, t)| *t)
        .unwrap_or(&["ok"]);
    let f_id = m.topic.as_deref().unwrap_or("price");
    let p_id = m.product.as_deref().or(current).unwrap_or("");
    let product = cat.product(p_id);
    let p = product.map(|p| p.spoken.as_str()).unwrap_or("this one");
    let name = product.map(|p| p.name.as_str()).unwrap_or("this camera");
    let f = aliases(f_id)[0];
    let def = cat.feature(f_id);
    let n = def.and_then(|d| d.need.as_deref()).unwrap_or("good");
    // For a comparison, the values of the camera at hand and of the other.
    let (v_id, o_id) = if m.intent == k::COMPARE {
        (current.unwrap_or(""), p_id)
    } else {
        (p_id, "")
    };
    let o = cat
        .product(o_id)
        .map(|p| p.spoken.as_str())
        .unwrap_or("the other one");
    let v = value(cat, v_id, f_id);
    let vo = value(cat, o_id, f_id);
    let slots = [
        ("p", p),
        ("name", name),
        ("v", v),
        ("verb", verb(f_id)),
        ("f", f),
        ("n", n),
        ("o", o),
        ("vo", vo),
    ];
    let mut text = fill(pick(rng, templates), &slots);
    if m.intent == k::COMPARE
        && let Some(better) = def.and_then(|d| d.better)
    {
        let val = |id: &str| {
            cat.product(id)
                .and_then(|p| p.features.get(f_id))
                .and_then(|v| v.value)
        };
        if let (Some(a), Some(b)) = (val(v_id), val(o_id)) {
            let this_better = match better {
                Better::Lower => a < b,
                Better::Higher => a > b,
            };
            let who = if this_better { "this one" } else { o };
            text = format!("{text} so {who} is better");
        }
    }
    for x in extra {
        text = format!("{text} and it also {} {}", verb(x), value(cat, p_id, x));
    }
    if style.formal && rng.random_bool(0.3) {
        text = format!(
            "{} {text}",
            pick(rng, &["sir", "certainly", "yes of course"])
        );
    } else if !style.formal && rng.random_bool(0.3) {
        text = format!("{} {text}", pick(rng, &["yeah", "oh", "ok", "right so"]));
    }
    spoken(&text)
}
