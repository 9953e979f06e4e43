//! What customers say: at least eight phrasings per intent, with fillers,
//! novice and advanced wording and the odd fragment.

use hri_shared::config::Catalog;
use hri_shared::record::Meaning;
use rand::Rng;

use super::{aliases, fill, pick, spoken};
use crate::meaning::customer as c;

const GREET: &[&str] = &[
    "excuse me",
    "hello",
    "hi there",
    "um excuse me",
    "hello excuse me",
    "hi can you help me",
    "excuse me can I ask something",
    "hey hi",
];
const NEED: &[&str] = &[
    "I'm looking for something {n}",
    "do you have a camera that is {n}",
    "I need a camera that's {n}",
    "uh I want something {n}",
    "I'm interested in a camera that is {n}",
    "which camera is {n}",
    "something {n} would be nice",
    "I am looking for a camera with good {f}",
    "I care mostly about the {f} I want it {n}",
];
const ASK: &[&str] = &[
    "what about the {f}",
    "how about the {f} of this one",
    "can you tell me about the {f}",
    "what is the {f} like",
    "and the {f}",
    "um what's the {f} on this camera",
    "I was wondering about the {f}",
    "tell me about its {f}",
    "what {f} does this camera have",
];
const COMPARE: &[&str] = &[
    "is this one better than {o} in {f}",
    "how does the {f} compare to {o}",
    "compared to {o} what about the {f}",
    "so is this one better than {o} camera",
    "uh what's the difference in {f} with {o}",
    "does this have better {f} than {o}",
    "which has the better {f} this or {o}",
    "and {o} how is its {f} compared to this",
];
const OTHER: &[&str] = &[
    "do you have any other cameras",
    "what else do you have",
    "and other possibilities",
    "can you show me another one",
    "any other options",
    "what other cameras are there",
    "is there something else",
    "um do you have anything different",
];
const BACKCHANNEL: &[&str] = &[
    "I see",
    "ok",
    "oh ok",
    "uh huh",
    "that sounds nice",
    "I see that's good",
    "ok thanks",
    "hmm interesting",
    "right",
];
const YES: &[&str] = &[
    "yes",
    "yeah",
    "yes exactly",
    "yes that's right",
    "uh yes please",
    "yeah I think so",
    "right yes",
    "sure",
];
const UNSURE: &[&str] = &[
    "I'm not sure",
    "not really",
    "I don't know yet",
    "hmm I haven't decided",
    "nothing special",
    "maybe I'm not sure",
    "I just want a good camera",
    "uh no idea really",
];
const ALONE: &[&str] = &[
    "I'm just looking thanks",
    "just browsing",
    "I'm ok thank you",
    "no thanks I'm just looking around",
    "I'd like to look by myself",
    "I'm fine just looking",
    "thanks I'll browse a bit",
    "no I'm good thanks",
];
const BYE: &[&str] = &[
    "thank you I'll think about it",
    "thanks a lot bye",
    "ok thank you very much",
    "well I will think about it thank you",
    "thanks for your help",
    "great thanks see you",
    "ok I'll come back later thanks",
    "thank you bye bye",
];
const FILLERS: &[&str] = &["uh", "um", "so", "well", "ok so", "hmm"];

/// Feature-specific questions a novice asks instead of naming the feature.
fn plain_question(feature: &str) -> &'static [&'static str] {
    match feature {
        "price" => &["how much is it", "how much does this camera cost"],
        "weight" => &["is it heavy", "how heavy is this camera"],
        "colors" => &[
            "how many colors does this camera come in",
            "what colors do you have",
        ],
        "battery" => &["how long does the battery last"],
        "optical_zoom" => &["how far can it zoom"],
        "storage" => &["how many pictures can it hold"],
        "iso" => &["is it good in the dark"],
        _ => &[],
    }
}

/// The clean text a customer says for `m`.
pub fn customer_text<R: Rng + ?Sized>(
    m: &Meaning,
    cat: &Catalog,
    advanced: bool,
    rng: &mut R,
) -> String {
    let f_id = m.topic.as_deref().unwrap_or("price");
    let al = aliases(f_id);
    // Advanced customers use the technical name, novices the plain one.
    let f = if advanced || al.len() == 1 {
        al[al.len() - 1]
    } else {
        al[0]
    };
    let f = if rng.random_bool(0.3) {
        pick(rng, al)
    } else {
        f
    };
    let def = cat.feature(f_id);
    let n = def.and_then(|d| d.need.as_deref()).unwrap_or("good");
    let o = m
        .product
        .as_deref()
        .and_then(|p| cat.product(p))
        .map(|p| p.spoken.as_str())
        .unwrap_or("the other one");
    let slots = [("f", f), ("n", n), ("o", o)];
    let text = match m.intent.as_str() {
        c::GREET => pick(rng, GREET).to_owned(),
        c::NEED => fill(pick(rng, NEED), &slots),
        c::ASK_FEATURE => {
            let plain = plain_question(f_id);
            if !plain.is_empty() && (!advanced && rng.random_bool(0.5) || rng.random_bool(0.15)) {
                pick(rng, plain).to_owned()
            } else {
                fill(pick(rng, ASK), &slots)
            }
        }
        c::COMPARE => fill(pick(rng, COMPARE), &slots),
        c::ASK_OTHER => pick(rng, OTHER).to_owned(),
        c::BACKCHANNEL => pick(rng, BACKCHANNEL).to_owned(),
        c::YES => pick(rng, YES).to_owned(),
        c::UNSURE => pick(rng, UNSURE).to_owned(),
        c::LEAVE_ALONE => pick(rng, ALONE).to_owned(),
        _ => pick(rng, BYE).to_owned(),
    };
    let mut text = spoken(&text);
    if rng.random_bool(0.18) {
        text = format!("{} {text}", pick(rng, FILLERS));
    }
    // A fragment: the speaker restarts ("I would like to... I am looking").
    if rng.random_bool(0.06) {
        let w: Vec<&str> = text.split_whitespace().collect();
        if w.len() > 3 {
            text = format!("{} {text}", w[..2].join(" "));
        }
    }
    text
}
