//! The five scenarios of the data collection (thesis 4.3.2) and the
//! behaviour ratios the thesis reports for them (tables 4.1 and 4.2).

use hri_shared::deictic::Conversation;

use super::model::Identity;

/// Object, or a person in an open/closed conversation, known or not.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scenario {
    /// A mutual friend, in an open conversation.
    OpenKnown,
    /// An unknown person, in an open conversation.
    OpenUnknown,
    /// A mutual friend, in a closed conversation (e.g. gossip).
    ClosedKnown,
    /// An unknown person, in a closed conversation.
    ClosedUnknown,
    /// A product or landmark.
    Object,
}

/// Shares of one scenario: pointing (gaze, casual, precise) and term
/// (descriptive, name only, none), as in the columns of tables 4.1/4.2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ratios {
    /// Gaze, casual, precise; sums to 1.
    pub pointing: [f64; 3],
    /// Descriptive, name only, no term; sums to 1.
    pub term: [f64; 3],
}

impl Scenario {
    /// The five, in the thesis tables' row order.
    pub const ALL: [Scenario; 5] = [
        Scenario::OpenKnown,
        Scenario::OpenUnknown,
        Scenario::ClosedKnown,
        Scenario::ClosedUnknown,
        Scenario::Object,
    ];

    /// Kebab-case name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::OpenKnown => "open-known",
            Scenario::OpenUnknown => "open-unknown",
            Scenario::ClosedKnown => "closed-known",
            Scenario::ClosedUnknown => "closed-unknown",
            Scenario::Object => "object",
        }
    }

    /// As the thesis tables title it.
    pub fn title(self) -> &'static str {
        match self {
            Scenario::OpenKnown => "Open/Known",
            Scenario::OpenUnknown => "Open/Unknown",
            Scenario::ClosedKnown => "Closed/Known",
            Scenario::ClosedUnknown => "Closed/Unknown",
            Scenario::Object => "Object",
        }
    }

    /// The scenario of a [`Scenario::name`]; `None` for any other text.
    pub fn parse(name: &str) -> Option<Scenario> {
        Scenario::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The referent's identity, with `name` for the known ones.
    pub fn identity(self, name: &str) -> Identity {
        match self {
            Scenario::OpenKnown | Scenario::ClosedKnown => Identity::KnownPerson {
                name: name.to_string(),
            },
            Scenario::OpenUnknown | Scenario::ClosedUnknown => Identity::UnknownPerson,
            Scenario::Object => Identity::Object,
        }
    }

    /// Objects are referred to in an open conversation (no social cost anyway).
    pub fn conversation(self) -> Conversation {
        match self {
            Scenario::ClosedKnown | Scenario::ClosedUnknown => Conversation::Closed,
            _ => Conversation::Open,
        }
    }

    /// The scenario a scene belongs to.
    pub fn of(identity: &Identity, conversation: Conversation) -> Scenario {
        match (identity, conversation) {
            (Identity::Object, _) => Scenario::Object,
            (Identity::KnownPerson { .. }, Conversation::Open) => Scenario::OpenKnown,
            (Identity::KnownPerson { .. }, Conversation::Closed) => Scenario::ClosedKnown,
            (Identity::UnknownPerson, Conversation::Open) => Scenario::OpenUnknown,
            (Identity::UnknownPerson, Conversation::Closed) => Scenario::ClosedUnknown,
        }
    }

    /// Table 4.1: what people did in the mall data collection.
    pub fn observed(self) -> Ratios {
        let (pointing, term) = match self {
            Scenario::OpenKnown => ([0.206, 0.706, 0.088], [0.402, 0.461, 0.137]),
            Scenario::OpenUnknown => ([0.265, 0.637, 0.098], [0.922, 0.0, 0.078]),
            Scenario::ClosedKnown => ([0.814, 0.167, 0.020], [0.245, 0.588, 0.167]),
            Scenario::ClosedUnknown => ([0.559, 0.373, 0.069], [0.951, 0.0, 0.049]),
            Scenario::Object => ([0.049, 0.333, 0.618], [0.980, 0.0, 0.020]),
        };
        Ratios { pointing, term }
    }

    /// Table 4.2: what the calibrated model predicted on the same trials.
    pub fn thesis_predicted(self) -> Ratios {
        let (pointing, term) = match self {
            Scenario::OpenKnown => ([0.196, 0.804, 0.0], [0.0, 1.0, 0.0]),
            Scenario::OpenUnknown => ([0.0, 0.804, 0.196], [0.99, 0.001, 0.0]),
            Scenario::ClosedKnown => ([1.0, 0.0, 0.0], [0.001, 0.99, 0.0]),
            Scenario::ClosedUnknown => ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
            Scenario::Object => ([0.0, 0.0, 1.0], [0.833, 0.0, 0.167]),
        };
        Ratios { pointing, term }
    }
}
