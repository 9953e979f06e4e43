//! How people speak of each catalog feature: its names, the adjectives of
//! wanting it, the verbs a clerk states it with, a novice's plain
//! questions, and the words that give it away (the interpreter's cues).
//! A catalog feature's `words` table says it for its own shop; the lists
//! here are the camera shop's, for the camera catalog's feature ids.

use hri_shared::config::Catalog;

/// The words of one feature.
#[derive(Debug, Clone, Copy)]
pub struct FeatureWords {
    /// Names, plain first, technical last ("battery", "battery life").
    pub names: &'static [&'static str],
    /// What a customer wants when this is the need ("light", "easy to carry").
    pub needs: &'static [&'static str],
    /// Verbs before the value ("weighs", "comes in at").
    pub verbs: &'static [&'static str],
    /// A novice's question without the feature's name.
    pub questions: &'static [&'static str],
    /// Further words or phrases that name the feature in speech.
    pub cues: &'static [&'static str],
}

/// The words of one feature of a catalog, borrowed from the catalog or
/// from the camera lists ([`FeatureWords`]'s fields, as slices).
#[derive(Debug, Clone)]
pub struct Words<'a> {
    /// Names, plain first, technical last.
    pub names: Vec<&'a str>,
    /// What a customer wants when this is the need.
    pub needs: Vec<&'a str>,
    /// Verbs before the value.
    pub verbs: Vec<&'a str>,
    /// A novice's question without the feature's name.
    pub questions: Vec<&'a str>,
    /// Further words or phrases that name the feature.
    pub cues: Vec<&'a str>,
}

const NONE: FeatureWords = FeatureWords {
    names: &["features"],
    needs: &["good"],
    verbs: &["has"],
    questions: &[],
    cues: &[],
};

/// The words of feature `id` in catalog `cat`: its `words` table where it
/// has one (an empty list falls back to the feature's `name`, its `need`,
/// "has"), else the camera lists of that id.
pub fn words_of<'a>(cat: &'a Catalog, id: &str) -> Words<'a> {
    let def = cat.feature(id);
    let Some((def, w)) = def.and_then(|d| d.words.as_ref().map(|w| (d, w))) else {
        let known = camera_words(id);
        let b = known.unwrap_or(NONE);
        let names = match def {
            Some(d) if known.is_none() => vec![d.name.as_str()],
            _ => b.names.to_vec(),
        };
        return Words {
            names,
            needs: b.needs.to_vec(),
            verbs: b.verbs.to_vec(),
            questions: b.questions.to_vec(),
            cues: b.cues.to_vec(),
        };
    };
    let or = |v: &'a [String], d: Vec<&'a str>| {
        if v.is_empty() {
            d
        } else {
            v.iter().map(String::as_str).collect()
        }
    };
    Words {
        names: or(&w.names, vec![def.name.as_str()]),
        needs: or(&w.needs, vec![def.need.as_deref().unwrap_or("good")]),
        verbs: or(&w.verbs, vec!["has"]),
        questions: or(&w.questions, Vec::new()),
        cues: or(&w.cues, Vec::new()),
    }
}

/// The camera shop's words of feature `id` (a neutral set for an unknown one).
pub fn feature_words(id: &str) -> FeatureWords {
    camera_words(id).unwrap_or(NONE)
}

fn camera_words(id: &str) -> Option<FeatureWords> {
    Some(match id {
        "price" => FeatureWords {
            names: &["price", "cost"],
            needs: &[
                "cheap",
                "affordable",
                "inexpensive",
                "not too expensive",
                "budget friendly",
            ],
            verbs: &["costs", "sells for", "goes for", "is priced at", "comes to"],
            questions: &[
                "how much is it",
                "how much does this camera cost",
                "is it expensive",
                "what does it cost",
            ],
            cues: &[
                "dollars",
                "bucks",
                "expensive",
                "pricey",
                "priced",
                "costs",
                "how much is",
                "how much would",
                "budget",
                "affordable",
                "inexpensive",
            ],
        },
        "weight" => FeatureWords {
            names: &["weight"],
            needs: &["light", "lightweight", "easy to carry", "not too heavy"],
            verbs: &["weighs", "weighs about", "comes in at", "is only"],
            questions: &[
                "is it heavy",
                "how heavy is this camera",
                "what does it weigh",
            ],
            cues: &[
                "grams",
                "heavy",
                "weighs",
                "weigh",
                "kilos",
                "lightweight",
                "easy to carry",
            ],
        },
        "colors" => FeatureWords {
            names: &["colors", "color"],
            needs: &["colorful"],
            verbs: &["comes in", "is available in", "is sold in"],
            questions: &[
                "how many colors does this camera come in",
                "what colors do you have",
                "does it come in other colours",
            ],
            cues: &["colours", "colour", "colorful", "black", "silver", "finish"],
        },
        "battery" => FeatureWords {
            names: &["battery", "battery life"],
            needs: &[
                "long lasting",
                "with a long battery life",
                "that lasts all day",
            ],
            verbs: &["lasts", "is rated for", "gives you", "manages"],
            questions: &[
                "how long does the battery last",
                "how many shots do I get on one charge",
            ],
            cues: &[
                "charge",
                "shots",
                "lasts",
                "lasting",
                "charging",
                "batteries",
            ],
        },
        "optical_zoom" => FeatureWords {
            names: &["zoom", "optical zoom"],
            needs: &["good zoom", "with a long zoom", "that can zoom far"],
            verbs: &["has", "gives you", "offers"],
            questions: &["how far can it zoom", "can it zoom in a lot"],
            cues: &["optical", "zooming", "telephoto", "magnification"],
        },
        "megapixels" => FeatureWords {
            names: &["resolution", "megapixels"],
            needs: &["high resolution", "with lots of megapixels", "really sharp"],
            verbs: &["has", "shoots at", "gives you"],
            questions: &["how sharp are the pictures", "how many pixels does it have"],
            cues: &["megapixel", "pixels", "sharp", "sharpness", "detail"],
        },
        "sensor_size" => FeatureWords {
            names: &["sensor size", "sensor"],
            needs: &["big sensor", "with a large sensor"],
            verbs: &["has", "uses", "is fitted with"],
            questions: &["how big is the sensor inside"],
            cues: &["sensors", "stacked", "small"],
        },
        "iso" => FeatureWords {
            names: &["ISO", "low light performance"],
            needs: &["good in low light", "good in the dark"],
            verbs: &["has", "goes to", "reaches"],
            questions: &[
                "is it good in the dark",
                "can it take pictures in dim rooms",
            ],
            cues: &["iso", "low light", "dark", "dim", "noise"],
        },
        "lens" => FeatureWords {
            names: &["lens"],
            needs: &["with a good lens"],
            verbs: &["has", "comes with", "uses"],
            questions: &["what kind of glass is on the front"],
            cues: &[
                "lenses",
                "millimetre",
                "millimeter",
                "aperture",
                "glass",
                "zeiss",
                "bright",
            ],
        },
        "screen" => FeatureWords {
            names: &["screen", "LCD"],
            needs: &["with a nice screen"],
            verbs: &["has", "comes with"],
            questions: &["can the display on the back turn around"],
            cues: &[
                "lcd",
                "display",
                "touch",
                "tilting",
                "flip",
                "viewfinder",
                "vari",
                "angle",
            ],
        },
        "wifi" => FeatureWords {
            names: &["wifi", "wireless"],
            needs: &["with wifi"],
            verbs: &["has", "comes with", "offers"],
            questions: &["can I send pictures to my phone"],
            cues: &[
                "bluetooth",
                "nfc",
                "snapbridge",
                "app",
                "send pictures",
                "wireless",
            ],
        },
        "storage" => FeatureWords {
            names: &["storage", "memory"],
            needs: &["lots of storage", "with plenty of memory"],
            verbs: &["holds", "stores", "fits"],
            questions: &[
                "how many photos fit on it",
                "how many pictures does the card take",
            ],
            cues: &["gigabyte", "card", "photos", "memory", "holds", "stores"],
        },
        "video" => FeatureWords {
            names: &["video", "video recording"],
            needs: &["good for video"],
            verbs: &["shoots", "records", "does"],
            questions: &["can it film my kids", "can I make movies with it"],
            cues: &[
                "4k",
                "film",
                "movies",
                "recording",
                "frames",
                "streaming",
                "autofocus",
            ],
        },
        _ => return None,
    })
}
