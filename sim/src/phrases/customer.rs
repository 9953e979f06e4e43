//! What customers say: questions with their context ("I'm going hiking
//! next month, which one would be light enough"), comparisons, follow-ups
//! that refer back ("and that one"), fillers and the odd restart; short
//! backchannels and answers stay short, as they are in real shops.

use hri_shared::config::Catalog;
use hri_shared::record::Meaning;
use rand::Rng;

use super::clerk::mention;
use super::domain::{nouns, pool, set};
use super::features::words_of;
use super::lexicon::{self as lx, draw};
use super::{fill, pick, spoken};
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
    "excuse me do you work here",
    "hello sorry can you help me for a second",
    "excuse me I'm looking at cameras and I have a question",
    "hi sorry to bother you do you have a minute",
];
/// Why a customer came: the context of a need or a question.
const CONTEXT: &[&str] = &[
    "I'm going {activity} in {place} next {time}",
    "we are planning a trip to {place} in {time}",
    "I take a lot of pictures of {subject}",
    "my {people} is into {activity}",
    "I'd love to take pictures of {subject} on {occasion}",
    "it's for {occasion} next {time}",
    "I'm traveling to {place} with {people}",
    "I usually photograph {subject} and {subject}",
    "I go {activity} a lot",
    "it's a present for {people}",
    "my old camera broke on {occasion}",
    "I'm starting a blog about {subject}",
];
const NEED: &[&str] = &[
    "I'm looking for something {n}",
    "do you have a camera that is {n}",
    "I need a camera that's {n}",
    "uh I want something {n}",
    "I'm interested in a camera that is {n}",
    "which camera is {n}",
    "something {n} would be nice",
    "I'm hoping for something {n}",
    "I'd like a camera that is {n}",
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
    "and what about the {f} on this model",
    "how is the {f}",
];
const COMPARE: &[&str] = &[
    "is this one better than {o} in {f}",
    "how does the {f} compare to {o}",
    "compared to {o} what about the {f}",
    "uh what's the difference in {f} with {o}",
    "does this have better {f} than {o}",
    "which has the better {f} {o} or this one",
    "and {o} how is its {f} compared to this",
    "is the {f} better on {o} or this one",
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
    "are there any alternatives to this one",
    "what other models would you suggest",
];
const BACKCHANNEL: &[&str] = &[
    "I see",
    "ok",
    "oh ok",
    "uh huh",
    "that sounds nice",
    "oh I see that's good",
    "hmm interesting",
    "ok got it",
    "mm hmm",
    "wow",
    "oh really",
    "I see ok",
    "that sounds nice actually",
    "oh ok I didn't know that",
    "hmm ok that's interesting",
    "I see that sounds really good",
];
const YES: &[&str] = &[
    "yes",
    "yeah",
    "yes exactly",
    "yes that's right",
    "uh yes please",
    "yeah I think so",
    "yes correct",
    "sure",
    "yep that's it",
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
    "I don't know what I want yet to be honest",
];
const ALONE: &[&str] = &[
    "I'm just looking thanks",
    "just browsing",
    "I'm ok thank you I'm just looking",
    "no thanks I'm just looking around",
    "I'd like to look by myself",
    "I'm fine just looking",
    "thanks I'll browse a bit",
    "no I'm good thanks just browsing",
    "I'd rather look on my own for now",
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
    "I need to think about it a bit more thanks for your help",
];
/// Tails a customer adds to a request: why it matters.
const WHY: &[&str] = &[
    "because I go {activity} a lot",
    "since it's for {occasion}",
    "for when I travel to {place}",
    "my {people} would use it too",
    "I mostly take pictures of {subject}",
];

fn open_slots<R: Rng + ?Sized>(text: &str, cat: &Catalog, rng: &mut R) -> String {
    let pools = [
        pool(cat, "occasions", lx::OCCASIONS),
        pool(cat, "activities", lx::ACTIVITIES),
        pool(cat, "places", lx::PLACES),
        pool(cat, "subjects", lx::SUBJECTS),
        pool(cat, "people", lx::PEOPLE),
        pool(cat, "times", lx::TIMES),
    ];
    let names = [
        "{occasion}",
        "{activity}",
        "{place}",
        "{subject}",
        "{people}",
        "{time}",
    ];
    let slots: Vec<(&str, &[&str])> = names
        .iter()
        .zip(&pools)
        .map(|(n, p)| (*n, p.as_slice()))
        .collect();
    lx::fill_open(text, &slots, rng, |_, w| w.to_owned())
}

/// The clean text a customer says for `m`.
pub fn customer_text<R: Rng + ?Sized>(
    m: &Meaning,
    cat: &Catalog,
    advanced: bool,
    rng: &mut R,
) -> String {
    let f_id = m.topic.as_deref().unwrap_or("price");
    let fw = words_of(cat, f_id);
    let al = fw.names.as_slice();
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
    let need = cat.feature(f_id).and_then(|d| d.need.as_deref());
    let n = match need {
        Some(n) if rng.random_bool(0.5) => n,
        _ => pick(rng, &fw.needs),
    };
    let o = m
        .product
        .as_deref()
        .map(|p| mention(cat, p, false, rng))
        .unwrap_or_else(|| "the other one".to_owned());
    let slots = [("f", f), ("n", n), ("o", o.as_str())];
    let contexts = set(cat, "customer.context", CONTEXT);
    let why = set(cat, "customer.why", WHY);
    let context = |rng: &mut R| pick(rng, &contexts).to_owned();
    let text = match m.intent.as_str() {
        c::GREET => pick(rng, &set(cat, "customer.greet", GREET)).to_owned(),
        c::NEED => {
            let t = fill(pick(rng, &set(cat, "customer.need", NEED)), &slots);
            match rng.random_range(0..10) {
                0..=6 => format!("{} so {t}", context(rng)),
                7..=8 => format!("{t} {}", pick(rng, &why)),
                _ => t,
            }
        }
        c::ASK_FEATURE => {
            let plain = &fw.questions;
            let q = if !plain.is_empty()
                && (!advanced && rng.random_bool(0.5) || rng.random_bool(0.15))
            {
                pick(rng, plain).to_owned()
            } else {
                fill(pick(rng, &set(cat, "customer.ask", ASK)), &slots)
            };
            match rng.random_range(0..10) {
                0..=4 => format!("{} {q}", context(rng)),
                5..=7 => format!("{q} {}", pick(rng, &why)),
                _ => q,
            }
        }
        c::COMPARE => {
            let q = fill(pick(rng, &set(cat, "customer.compare", COMPARE)), &slots);
            if rng.random_bool(0.6) {
                format!("{} {q}", context(rng))
            } else {
                q
            }
        }
        c::ASK_OTHER => {
            let q = pick(rng, &set(cat, "customer.other", OTHER)).to_owned();
            if rng.random_bool(0.6) {
                format!("{} {q}", context(rng))
            } else {
                q
            }
        }
        c::BACKCHANNEL => pick(rng, &set(cat, "customer.backchannel", BACKCHANNEL)).to_owned(),
        c::YES => pick(rng, &set(cat, "customer.yes", YES)).to_owned(),
        c::UNSURE => pick(rng, &set(cat, "customer.unsure", UNSURE)).to_owned(),
        c::LEAVE_ALONE => pick(rng, &set(cat, "customer.alone", ALONE)).to_owned(),
        _ => pick(rng, &set(cat, "customer.bye", BYE)).to_owned(),
    };
    let mut text = nouns(cat, spoken(&open_slots(&text, cat, rng)));
    if rng.random_bool(0.2) {
        text = format!("{} {text}", draw(rng, lx::CUSTOMER_FILLERS));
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
