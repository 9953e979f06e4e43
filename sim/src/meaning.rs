//! The meanings the simulator speaks in: intent names of customers and
//! clerks, and how one meaning is judged against an acceptable one.

use hri_shared::record::Meaning;

/// Customer intents.
pub mod customer {
    /// Walks in (a movement, no speech).
    pub const ENTER: &str = "enter";
    /// Says hello.
    pub const GREET: &str = "greet";
    /// States what they look for (topic: the feature).
    pub const NEED: &str = "need";
    /// Asks about a feature of the camera at hand (topic: the feature).
    pub const ASK_FEATURE: &str = "ask_feature";
    /// Compares the current camera with another (product: the other).
    pub const COMPARE: &str = "compare";
    /// Asks for another camera.
    pub const ASK_OTHER: &str = "ask_other";
    /// "I see", "okay": acknowledges without asking; the turn goes back to the clerk.
    pub const BACKCHANNEL: &str = "backchannel";
    /// Agrees (to a need confirmation or an invitation).
    pub const YES: &str = "yes";
    /// Neither yes nor no.
    pub const UNSURE: &str = "unsure";
    /// Asks to look around alone.
    pub const LEAVE_ALONE: &str = "leave_alone";
    /// Thanks the clerk and says goodbye.
    pub const THANKS_BYE: &str = "thanks_bye";
    /// Walks to a display on their own (a movement; product: the display).
    pub const WALK: &str = "walk";
    /// Walks out without a word (a movement).
    pub const LEAVE: &str = "leave";
}

/// Clerk intents.
pub mod clerk {
    /// Says hello.
    pub const GREET: &str = "greet";
    /// Offers help ("can I help you?").
    pub const OFFER_HELP: &str = "offer_help";
    /// States a feature of a product (answer or proactive).
    pub const FEATURE: &str = "feature";
    /// Compares the camera at hand with another (product: the other).
    pub const COMPARE: &str = "compare";
    /// Asks what the customer looks for.
    pub const ASK_NEED: &str = "ask_need";
    /// Checks a need the customer implied (topic: the feature).
    pub const CONFIRM_NEED: &str = "confirm_need";
    /// Presents a camera, guiding the customer to it when elsewhere.
    pub const INTRODUCE: &str = "introduce";
    /// Invites the customer to try the camera at hand.
    pub const INVITE_TRY: &str = "invite_try";
    /// Tells the customer to take their time and leaves them.
    pub const LET_BROWSE: &str = "let_browse";
    /// Says goodbye.
    pub const FAREWELL: &str = "farewell";
    /// Goes to the customer's display without a word.
    pub const FOLLOW: &str = "follow";
    /// Does nothing: acceptable where leaving the customer alone is right.
    pub const WAIT: &str = "wait";
}

/// A meaning from its parts (ids of the catalog's features and products).
pub fn meaning(intent: &str, topic: Option<&str>, product: Option<&str>) -> Meaning {
    Meaning {
        intent: intent.to_owned(),
        topic: topic.map(str::to_owned),
        product: product.map(str::to_owned),
    }
}

/// Whether `said` counts as `ok`. A meaning without a product refers to
/// the camera at hand (`current`); comparisons are judged on the feature
/// alone, since a comparison names both cameras.
pub fn matches(said: &Meaning, ok: &Meaning, current: Option<&str>) -> bool {
    if said.intent != ok.intent {
        return false;
    }
    if ok.topic.is_some() && said.topic != ok.topic {
        return false;
    }
    if ok.intent == clerk::COMPARE || ok.product.is_none() {
        return true;
    }
    said.product.as_deref().or(current) == ok.product.as_deref()
}

/// Whether `said` matches any of `ok`.
pub fn any_matches(said: &Meaning, ok: &[Meaning], current: Option<&str>) -> bool {
    ok.iter().any(|m| matches(said, m, current))
}

/// Whether doing nothing is acceptable.
pub fn wait_ok(ok: &[Meaning]) -> bool {
    ok.iter().any(|m| m.intent == clerk::WAIT)
}
