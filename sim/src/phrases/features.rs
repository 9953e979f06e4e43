//! How people speak of each catalog feature: its names, the adjectives of
//! wanting it, the verbs a clerk states it with, a novice's plain
//! questions, and the words that give it away (the interpreter's cues).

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

const NONE: FeatureWords = FeatureWords {
    names: &["features"],
    needs: &["good"],
    verbs: &["has"],
    questions: &[],
    cues: &[],
};

/// The words of feature `id` (a neutral set for an unknown one).
pub fn feature_words(id: &str) -> FeatureWords {
    match id {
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
        _ => NONE,
    }
}
