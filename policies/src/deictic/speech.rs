//! Reference terms for the chosen behaviour (thesis 4.3.4): the name, a
//! descriptive term (a visible attribute or the landmark the referent is
//! by), or a plain "that person" / "over there"; and sentences built on them.

use super::model::{Identity, Referent};

/// Where the words of a reference term come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TermSource {
    /// A known person's name.
    Name,
    /// A describable attribute, by its key (`badge`, `near`, ...).
    Attribute(String),
    /// Nothing to describe by: "that person", "over there".
    Plain,
}

/// The words that single out the referent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReferenceTerm {
    /// The words, e.g. "the person with the blue badge".
    pub text: String,
    /// Where they come from.
    pub source: TermSource,
}

/// Keys worn on the body: "in the blue jacket" rather than "with the ...".
const CLOTHING: [&str; 11] = [
    "shirt", "t-shirt", "jacket", "coat", "dress", "sweater", "hoodie", "hat", "cap", "skirt",
    "top",
];

/// `label` names an object; it is not a description.
const LABEL: &str = "label";
const NEAR: &str = "near";

fn is_colour(key: &str) -> bool {
    key == "colour" || key == "color"
}

fn words(value: &str) -> String {
    value.trim().replace('_', " ")
}

/// The attribute a descriptive term is built from: a colour first, then a
/// badge, then any other visible attribute (by key), and the landmark the
/// referent stands by last. None when nothing describes the referent, and
/// then no descriptive behaviour can be performed.
pub fn descriptive_attribute(referent: &Referent) -> Option<(&str, &str)> {
    let attrs = || {
        referent
            .attributes
            .iter()
            .filter(|(k, v)| k.as_str() != LABEL && !v.trim().is_empty())
            .map(|(k, v)| (k.as_str(), v.as_str()))
    };
    attrs()
        .find(|(k, _)| is_colour(k))
        .or_else(|| attrs().find(|(k, _)| *k == "badge"))
        .or_else(|| attrs().find(|(k, _)| *k != NEAR))
        .or_else(|| attrs().find(|(k, _)| *k == NEAR))
}

/// "with the blue badge", "in the red jacket", "by the coffee shop";
/// colours are handled by the caller as adjectives.
fn attribute_phrase(key: &str, value: &str) -> String {
    let (key, value) = (words(key), words(value));
    if key == NEAR {
        format!("by the {value}")
    } else if CLOTHING.contains(&key.as_str()) {
        format!("in the {value} {key}")
    } else {
        format!("with the {value} {key}")
    }
}

fn describe(noun: &str, key: &str, value: &str) -> String {
    if is_colour(key) {
        if noun == "person" {
            format!("the person in {}", words(value))
        } else {
            format!("the {} {noun}", words(value))
        }
    } else {
        format!("the {noun} {}", attribute_phrase(key, value))
    }
}

/// The reference term for a behaviour with or without a descriptive term.
/// A known person is always named (4.4.2.2); a descriptive term is added
/// after the name when one is asked for. Without a describable attribute a
/// descriptive request falls back to the plain term.
pub fn reference_term(referent: &Referent, descriptive: bool) -> ReferenceTerm {
    let attribute = descriptive
        .then(|| descriptive_attribute(referent))
        .flatten();
    let label = referent
        .attributes
        .get(LABEL)
        .map(|l| words(l))
        .filter(|l| !l.is_empty());
    let noun = match referent.identity {
        Identity::Object => label.clone().unwrap_or_else(|| "one".into()),
        _ => "person".into(),
    };
    let described = attribute.map(|(k, v)| (k.to_string(), describe(&noun, k, v)));
    match (&referent.identity, described) {
        (Identity::KnownPerson { name }, None) => ReferenceTerm {
            text: name.clone(),
            source: TermSource::Name,
        },
        (Identity::KnownPerson { name }, Some((key, text))) => ReferenceTerm {
            text: format!("{name}, {text}"),
            source: TermSource::Attribute(key),
        },
        (_, Some((key, text))) => ReferenceTerm {
            text,
            source: TermSource::Attribute(key),
        },
        (Identity::UnknownPerson, None) => ReferenceTerm {
            text: "that person".into(),
            source: TermSource::Plain,
        },
        (Identity::Object, None) => ReferenceTerm {
            text: match label {
                Some(l) => format!("the {l} over there"),
                None => "that one over there".into(),
            },
            source: TermSource::Plain,
        },
    }
}

/// Puts a term into a sentence frame at `{ref}` ("So you think {ref} has
/// poor fashion sense?"), capitalising it when it opens the sentence.
pub fn compose(frame: &str, term: &str) -> String {
    let sentence = frame.replace("{ref}", term);
    let mut chars = sentence.chars();
    match chars.next() {
        Some(first) => first.to_uppercase().chain(chars).collect(),
        None => sentence,
    }
}

#[cfg(test)]
mod tests {
    use super::super::geometry::Point;
    use super::*;

    fn referent(identity: Identity, attrs: &[(&str, &str)]) -> Referent {
        Referent {
            id: "r".into(),
            position: Point::new(1.0, 0.0),
            identity,
            attributes: attrs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        }
    }

    #[test]
    fn spec_example_term_uses_the_badge_before_the_landmark() {
        let r = referent(
            Identity::UnknownPerson,
            &[("badge", "blue"), ("near", "coffee_shop")],
        );
        assert_eq!(
            reference_term(&r, true).text,
            "the person with the blue badge"
        );
        assert_eq!(reference_term(&r, false).text, "that person");
        let by = referent(Identity::UnknownPerson, &[("near", "coffee_shop")]);
        assert_eq!(
            reference_term(&by, true).text,
            "the person by the coffee shop"
        );
        let worn = referent(Identity::UnknownPerson, &[("jacket", "red")]);
        assert_eq!(
            reference_term(&worn, true).text,
            "the person in the red jacket"
        );
    }

    #[test]
    fn known_people_are_named() {
        let r = referent(
            Identity::KnownPerson {
                name: "Tanaka-san".into(),
            },
            &[("badge", "green")],
        );
        let plain = reference_term(&r, false);
        assert_eq!(plain.text, "Tanaka-san");
        assert_eq!(plain.source, TermSource::Name);
        assert_eq!(
            reference_term(&r, true).text,
            "Tanaka-san, the person with the green badge"
        );
    }

    #[test]
    fn objects_use_their_label_and_colour() {
        let r = referent(Identity::Object, &[("label", "Nikon"), ("colour", "black")]);
        assert_eq!(reference_term(&r, true).text, "the black Nikon");
        assert_eq!(reference_term(&r, false).text, "the Nikon over there");
        let bare = referent(Identity::Object, &[]);
        assert!(descriptive_attribute(&bare).is_none());
        assert_eq!(reference_term(&bare, true).text, "that one over there");
    }

    #[test]
    fn compose_fills_and_capitalises() {
        assert_eq!(
            compose("{ref} has poor fashion sense?", "that person"),
            "That person has poor fashion sense?"
        );
        assert_eq!(
            compose("So you think {ref} is nice?", "Tanaka-san"),
            "So you think Tanaka-san is nice?"
        );
    }
}
