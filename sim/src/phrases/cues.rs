//! The words that give an utterance's intent away, shared by the phrase
//! templates (every main clause carries one of its intent's cues) and the
//! interpreter (which reads intents from them). Phrases are matched as
//! contiguous words.

use crate::meaning::{clerk as k, customer as c};

/// Presenting a camera; wins over any feature the utterance mentions.
pub const INTRODUCE: &[&str] = &[
    "show you",
    "introduce",
    "this way",
    "over here we have",
    "follow me",
    "have a look at",
    "take you to",
    "want to show",
];
/// Comparing two cameras in a feature.
pub const COMPARE: &[&str] = &[
    "compared",
    "versus",
    "whereas",
    "while",
    "than",
    "better",
    "difference",
    "both",
];
/// Checking the customer's need.
pub const CONFIRM: &[&str] = &[
    "so you need",
    "so you want",
    "so you're looking",
    "so you are looking",
    "important to you",
    "if I understand",
    "you mentioned",
    "is that right",
    "did I get that right",
    "if I got that right",
];

/// Cues of the clerk intents that state no feature, by intent.
pub const CLERK_OTHER: &[(&str, &[&str])] = &[
    (
        k::GREET,
        &[
            "welcome",
            "hello",
            "hi",
            "good morning",
            "good afternoon",
            "good evening",
            "nice to see you",
        ],
    ),
    (
        k::OFFER_HELP,
        &["help", "assist", "can I do for you", "in particular today"],
    ),
    (
        k::ASK_NEED,
        &[
            "what kind",
            "what sort",
            "use it for",
            "use the camera for",
            "in mind",
            "planning to",
            "what type",
        ],
    ),
    (
        k::INVITE_TRY,
        &[
            "try",
            "pick it up",
            "hold it",
            "feel free",
            "go ahead",
            "in your hands",
            "test it",
        ],
    ),
    (
        k::LET_BROWSE,
        &[
            "take your time",
            "look around",
            "counter",
            "call me",
            "no rush",
            "wave",
            "browse",
            "looking around",
        ],
    ),
    (
        k::FAREWELL,
        &[
            "thank you for coming",
            "thanks for stopping by",
            "bye",
            "have a nice day",
            "have a great day",
            "come again",
            "thanks for visiting",
            "see you again",
            "good luck",
        ],
    ),
];

/// A customer comparing cameras.
pub const CUSTOMER_COMPARE: &[&str] = &[
    "compared",
    "compare",
    "than",
    "better",
    "difference",
    "versus",
    "or this one",
];
/// A customer stating a need.
pub const CUSTOMER_NEED: &[&str] = &[
    "looking for",
    "I need",
    "I want",
    "interested in",
    "would be nice",
    "I care",
    "I'd like",
    "hoping for",
    "do you have a camera",
    "which camera is",
    "something",
];

/// Cues of the customer intents that name no feature, by intent, in the
/// order ties are broken.
pub const CUSTOMER_OTHER: &[(&str, &[&str])] = &[
    (
        c::LEAVE_ALONE,
        &[
            "just looking",
            "browsing",
            "by myself",
            "on my own",
            "looking around",
            "browse",
        ],
    ),
    (
        c::ASK_OTHER,
        &[
            "other",
            "else",
            "another",
            "different",
            "options",
            "alternatives",
        ],
    ),
    (
        c::UNSURE,
        &[
            "not sure",
            "don't know",
            "no idea",
            "haven't decided",
            "nothing special",
            "a good camera",
            "not really",
        ],
    ),
    (
        c::THANKS_BYE,
        &[
            "bye",
            "think about it",
            "come back",
            "see you",
            "thanks for your help",
            "thank you very much",
            "thanks a lot",
        ],
    ),
    (
        c::GREET,
        &["excuse me", "hello", "hi", "hey", "can you help me"],
    ),
    (
        c::YES,
        &[
            "yes",
            "yeah",
            "exactly",
            "that's right",
            "correct",
            "yep",
            "sure",
        ],
    ),
    (
        c::BACKCHANNEL,
        &[
            "i see",
            "uh huh",
            "ok",
            "interesting",
            "sounds",
            "got it",
            "mm hmm",
            "wow",
            "really",
            "nice",
        ],
    ),
];
