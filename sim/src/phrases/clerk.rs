//! What clerks say, composed as real clerks' turns are: an opener or a
//! false start, the main clause that carries the meaning (one of several
//! templates per intent, in the demonstrator's own selection), facts
//! added in varying order, a hedge, and a remark about use or buyers from
//! the open word classes of [`super::lexicon`]. Numbers are said in
//! different ways, products by full name, short name or pronoun.

use hri_shared::config::{Better, Catalog};
use hri_shared::record::Meaning;
use rand::Rng;

use super::domain::{nouns, pool, set};
use super::features::words_of;
use super::lexicon::{self as lx, draw};
use super::numbers::say_numbers;
use super::{fill, pick, spoken};
use crate::meaning::clerk as k;

/// A demonstrator's way of speaking and acting.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// A short name, written in records as the demonstrator.
    pub id: String,
    /// Acts on yields quickly; a passive clerk waits longer and sometimes not at all.
    pub proactive: bool,
    /// Opens some answers with "certainly", "of course".
    pub formal: bool,
    /// Chance of adding one or two more facts to a feature statement.
    pub long: f64,
    /// Chance of each optional part of a turn (opener, hedge, remark).
    pub chatty: f64,
    /// Which templates of each intent this demonstrator uses (a bit mask
    /// over template indices): two demonstrators share only some wordings.
    pub wording: u32,
    /// Features this demonstrator presents first, in order, when the
    /// customer's need does not decide (the domain's `feature_orders`
    /// replace the camera shop's, see [`crate::human_clerk`]).
    pub feature_order: Vec<String>,
}

fn order(ids: &[&str]) -> Vec<String> {
    ids.iter().map(|s| (*s).to_owned()).collect()
}

impl Style {
    /// The four demonstrators of the simulated shops.
    pub fn demonstrators() -> Vec<Style> {
        vec![
            Style {
                id: "sk-1".into(),
                proactive: true,
                formal: false,
                long: 0.55,
                chatty: 0.7,
                wording: 0b1011_0110_1101,
                feature_order: order(&["price", "weight", "battery", "optical_zoom"]),
            },
            Style {
                id: "sk-2".into(),
                proactive: true,
                formal: true,
                long: 0.4,
                chatty: 0.55,
                wording: 0b0110_1101_1011,
                feature_order: order(&["megapixels", "sensor_size", "lens", "iso"]),
            },
            Style {
                id: "sk-3".into(),
                proactive: false,
                formal: true,
                long: 0.25,
                chatty: 0.45,
                wording: 0b1101_1011_0110,
                feature_order: order(&["weight", "screen", "wifi", "price"]),
            },
            Style {
                id: "sk-4".into(),
                proactive: false,
                formal: false,
                long: 0.35,
                chatty: 0.6,
                wording: 0b0111_0111_0111,
                feature_order: order(&["optical_zoom", "video", "storage", "colors"]),
            },
        ]
    }
}

/// Main clauses per clerk intent. Slots: {p} the product as mentioned
/// (name or pronoun), {name} its name, {v} the value, {verb}, {f} the
/// feature's name, {n} a need adjective, {o}/{vo} the other camera and its
/// value, and the open classes {occasion} {activity} {place} {subject}
/// {praise} {adv} {buyers} {time}.
pub const CLERK_TEMPLATES: &[(&str, &[&str])] = &[
    (
        k::GREET,
        &[
            "hello and welcome to our shop",
            "hi there welcome in",
            "good afternoon and welcome",
            "good morning and welcome to the store",
            "hello welcome it's nice to see you",
            "hi welcome come on in",
            "good evening welcome to our little shop",
            "hello there and welcome",
        ],
    ),
    (
        k::OFFER_HELP,
        &[
            "can I help you with anything today",
            "is there anything I can help you with",
            "how can I help you today",
            "may I help you find something",
            "would you like some help finding a camera",
            "what can I do for you today",
            "can I assist you with something",
            "let me know if I can help you with anything",
        ],
    ),
    (
        k::FEATURE,
        &[
            "{p} {verb} {v}",
            "the {f} on {p} is {v}",
            "as for the {f} {p} {verb} {v}",
            "when it comes to {f} {p} {verb} {v}",
            "{p} {verb} {v} when it comes to {f}",
            "in terms of {f} {p} {verb} {v}",
            "{v} that is the {f} of {p}",
            "with {p} you get {v} for the {f}",
            "about the {f} {p} {verb} {v}",
            "and the {f} {p} {verb} {v}",
        ],
    ),
    (
        k::COMPARE,
        &[
            "this one has {v} whereas {o} has {vo}",
            "{o} has {vo} while this one has {v}",
            "compared to {o} this one has {v}",
            "for the {f} this has {v} versus {vo} on {o}",
            "{o} gives you {vo} whereas this one gives you {v}",
            "the difference in {f} is {v} here and {vo} on {o}",
        ],
    ),
    (
        k::ASK_NEED,
        &[
            "what kind of camera are you looking for",
            "what sort of pictures do you usually take",
            "what will you mostly use the camera for",
            "do you have something in mind already",
            "what are you planning to photograph",
            "what kind of photography do you do",
            "is there a particular type of camera you have in mind",
            "what would you like to use it for",
        ],
    ),
    (
        k::CONFIRM_NEED,
        &[
            "so you need something {n}",
            "so you want a camera that is {n} is that right",
            "so you're looking for something {n}",
            "if I understand you correctly it should be {n}",
            "so something {n} is important to you",
            "ok so you need a camera that's {n} did I get that right",
            "you mentioned you want something {n}",
            "so you are looking for a camera that is {n}",
        ],
    ),
    (
        k::INTRODUCE,
        &[
            "let me show you {name} over here",
            "this way please let me show you {name}",
            "over here we have {name}",
            "please follow me I'd like to show you {name}",
            "let me introduce {name} to you",
            "come this way this is {name}",
            "have a look at {name} over here",
            "I want to show you {name}",
        ],
    ),
    (
        k::INVITE_TRY,
        &[
            "please pick it up and give it a try",
            "feel free to try it out",
            "go ahead and take a few pictures with it",
            "you can hold it if you like",
            "please try {p} yourself",
            "why don't you try it and see how it feels in your hands",
            "go ahead and test it on something over there",
            "feel free to pick it up",
        ],
    ),
    (
        k::LET_BROWSE,
        &[
            "sure take your time",
            "no problem please look around as long as you like",
            "of course I'll be over at the counter",
            "sure just call me if you need anything",
            "no rush take your time and look around",
            "alright enjoy looking around",
            "of course please browse as long as you like",
            "sure I'll be at the counter just wave",
        ],
    ),
    (
        k::FAREWELL,
        &[
            "thank you for coming",
            "thanks for stopping by",
            "have a nice day and come again",
            "have a great day bye",
            "thanks for visiting",
            "ok bye and good luck",
            "see you again soon",
            "thank you for coming in today",
        ],
    ),
];

/// Remarks after a main clause, by intent; none names a feature or an intent.
fn remarks(intent: &str) -> &'static [&'static str] {
    match intent {
        k::GREET => &[
            "it's a {praise} day out there isn't it",
            "we just got some new models in this {time}",
            "lots of people come in for {occasion} these days",
        ],
        k::OFFER_HELP => &[
            "we have some {praise} cameras for {occasion}",
            "we have quite a few new models for {activity}",
            "a lot of {buyers} come in this time of year",
        ],
        k::FEATURE | k::COMPARE => &[
            "so it's {praise} for {occasion}",
            "which is {adv} handy for {activity}",
            "a lot of {buyers} love that about it",
            "so you could take it {activity} in {place} no problem",
            "that's {adv} nice if you photograph {subject}",
            "people who go to {place} tell me it's {praise}",
            "it's {praise} for {subject} and {subject}",
            "we sold quite a few to {buyers} for that reason",
            "if you take {your} to {place} it's {praise}",
            "I took mine to {place} last {time} and it was {praise}",
            "it's {praise} for {subject} {subject} or even {subject}",
            "{your} would enjoy it on {occasion}",
        ],
        k::ASK_NEED => &[
            "for example {occasion} or {subject}",
            "like {activity} or {subject}",
            "things like {subject} or {occasion}",
            "maybe {occasion} or {activity} in {place}",
        ],
        k::CONFIRM_NEED => &[
            "for {occasion}",
            "for {activity} in {place}",
            "that makes sense for {subject}",
            "for taking pictures of {subject}",
        ],
        k::INTRODUCE => &[
            "it's one of our {praise} models",
            "{your} might like it for {occasion}",
            "I use one myself for {activity}",
            "a lot of {buyers} pick it for {occasion}",
            "it's {adv} popular with {buyers}",
            "people take it to {place} all the time",
        ],
        k::INVITE_TRY => &[
            "the {subject} over there make a nice target",
            "it's the best way to get a feeling for it",
            "it's {adv} comfortable to use",
        ],
        k::LET_BROWSE => &[
            "if a question comes up",
            "whenever you are ready",
            "there is no pressure at all",
        ],
        k::FAREWELL => &[
            "with {occasion}",
            "and have fun in {place}",
            "and enjoy {activity}",
        ],
        _ => &[],
    }
}

/// Ways a further fact joins the main clause; {q} is the pronoun.
const EXTRA: &[&str] = &[
    "and {q} also {verb} {v}",
    "plus {q} {verb} {v}",
    "on top of that {q} {verb} {v}",
    "and by the way {q} {verb} {v}",
    "and {q} {verb} {v} too",
    "oh and {q} {verb} {v}",
];

/// A template of `templates` in the demonstrator's selection.
fn own<'a, R: Rng + ?Sized>(rng: &mut R, style: &Style, templates: &[&'a str]) -> &'a str {
    let mine: Vec<&str> = templates
        .iter()
        .enumerate()
        .filter(|(i, _)| style.wording & (1 << (i % 12)) != 0)
        .map(|(_, t)| *t)
        .collect();
    if mine.is_empty() {
        pick(rng, templates)
    } else {
        pick(rng, &mine)
    }
}

/// Open-class slots filled for one turn.
fn open_slots<R: Rng + ?Sized>(text: &str, cat: &Catalog, rng: &mut R) -> String {
    let pools = [
        ("{occasion}", pool(cat, "occasions", lx::OCCASIONS)),
        ("{activity}", pool(cat, "activities", lx::ACTIVITIES)),
        ("{place}", pool(cat, "places", lx::PLACES)),
        ("{subject}", pool(cat, "subjects", lx::SUBJECTS)),
        ("{praise}", pool(cat, "praise", lx::PRAISE)),
        ("{adv}", pool(cat, "adverbs", lx::ADVERBS)),
        ("{buyers}", pool(cat, "buyers", lx::BUYERS)),
        ("{time}", pool(cat, "times", lx::TIMES)),
        ("{your}", pool(cat, "people", lx::PEOPLE)),
    ];
    let slots: Vec<(&str, &[&str])> = pools.iter().map(|(n, p)| (*n, p.as_slice())).collect();
    lx::fill_open(text, &slots, rng, |slot, w| {
        // The clerk speaks of the customer's people, not of their own.
        match w.strip_prefix("my ") {
            Some(rest) if slot == "{your}" => format!("your {rest}"),
            _ => w.to_owned(),
        }
    })
}

fn value<'a>(cat: &'a Catalog, p: &str, f: &str) -> &'a str {
    cat.product(p)
        .and_then(|p| p.features.get(f))
        .map(|v| v.text.as_str())
        .unwrap_or("that")
}

/// A product named in full, by a short name, or (when it is the camera at
/// hand and `pronoun` allows) as "it" or "this one".
pub fn mention<R: Rng + ?Sized>(cat: &Catalog, id: &str, pronoun: bool, rng: &mut R) -> String {
    let Some(p) = cat.product(id) else {
        return "this one".to_owned();
    };
    if pronoun && rng.random_bool(0.45) {
        return pick(rng, &["it", "this one", "this camera", "this model"]).to_owned();
    }
    let name: Vec<&str> = p.name.split_whitespace().collect();
    match rng.random_range(0..10) {
        0..=2 => format!("the {}", p.name),
        3..=5 => p.spoken.clone(),
        6 | 7 if name.len() > 1 => format!("the {}", name[1]),
        8 | 9 if name.len() > 2 => format!("the {} {}", name[0], name[2]),
        _ => p.spoken.clone(),
    }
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
    let templates = set(cat, &format!("clerk.{}", m.intent), templates);
    let f_id = m.topic.as_deref().unwrap_or("price");
    let fw = words_of(cat, f_id);
    let p_id = m.product.as_deref().or(current).unwrap_or("");
    let at_hand = current == Some(p_id);
    let def = cat.feature(f_id);
    let need = def.and_then(|d| d.need.as_deref());
    let n = if rng.random_bool(0.5) {
        need.unwrap_or(fw.needs[0])
    } else {
        pick(rng, &fw.needs)
    };
    // For a comparison, the values of the camera at hand and of the other.
    let (v_id, o_id) = if m.intent == k::COMPARE {
        (current.unwrap_or(""), p_id)
    } else {
        (p_id, "")
    };
    let p = if m.intent == k::INTRODUCE {
        mention(cat, p_id, false, rng)
    } else {
        mention(cat, p_id, at_hand, rng)
    };
    let o = mention(cat, o_id, false, rng);
    let v = say_numbers(value(cat, v_id, f_id), rng);
    let vo = say_numbers(value(cat, o_id, f_id), rng);
    let verb = pick(rng, &fw.verbs);
    let f = pick(rng, &fw.names);
    let slots = [
        ("p", p.as_str()),
        ("name", p.as_str()),
        ("v", v.as_str()),
        ("verb", verb),
        ("f", f),
        ("n", n),
        ("o", o.as_str()),
        ("vo", vo.as_str()),
    ];
    let mut text = fill(own(rng, style, &templates), &slots);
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
            let who = if this_better { "this one" } else { o.as_str() };
            text = format!("{text} so {who} is better");
        }
    }
    // Further facts, in the order they come to mind.
    let extras = set(cat, "clerk.extra", EXTRA);
    for x in extra {
        let xw = words_of(cat, x);
        let q = pick(rng, &["it", "this one", "the camera"]);
        let clause = fill(
            pick(rng, &extras),
            &[
                ("q", q),
                ("verb", pick(rng, &xw.verbs)),
                ("v", &say_numbers(value(cat, p_id, x), rng)),
            ],
        );
        text = format!("{text} {clause}");
    }
    let chatty = style.chatty.clamp(0.0, 1.0);
    let key = if m.intent == k::COMPARE {
        k::FEATURE
    } else {
        m.intent.as_str()
    };
    let r = set(cat, &format!("clerk.remarks.{key}"), remarks(&m.intent));
    if !r.is_empty() && rng.random_bool(chatty * 0.9) {
        text = format!("{text} {}", pick(rng, &r));
        if rng.random_bool(chatty * 0.3) {
            text = format!("{text} and {}", pick(rng, &r));
        }
    }
    // Hedges go before facts, openers and false starts before anything.
    if matches!(m.intent.as_str(), k::FEATURE | k::COMPARE) && rng.random_bool(chatty * 0.4) {
        text = format!("{} {text}", draw(rng, lx::HEDGES));
    }
    if rng.random_bool(chatty * 0.12) {
        text = format!("{} {text}", pick(rng, lx::FALSE_STARTS));
    }
    if style.formal && rng.random_bool(0.3) {
        let o = pick(rng, &["certainly", "yes of course", "of course", "indeed"]);
        text = format!("{o} {text}");
    } else if rng.random_bool(chatty * 0.6) {
        text = format!("{} {text}", draw(rng, lx::CLERK_OPENERS));
    }
    nouns(cat, spoken(&open_slots(&text, cat, rng)))
}
