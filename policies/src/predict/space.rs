//! The robot action space (ch. 2.4.3.4): a clerk action becomes (speech
//! cluster or none, target formation); class 0 is "no action".

use hri_shared::record::{Formation, Session};
use serde::{Deserialize, Serialize};

/// Where a typical utterance came from: a clerk action of the training
/// data, so an evaluator can look up what it meant.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SourceRef {
    /// The training session's id.
    pub session: String,
    /// The action's index in that session's record.
    pub index: usize,
}

/// A wording the robot can say, with the clerk action it came from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Wording {
    /// The words to say.
    pub text: String,
    /// The clerk action they were said in.
    pub source: SourceRef,
}

/// One speech cluster of clerk utterances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeechCluster {
    /// The cluster's typical utterance over all its members.
    pub typical: String,
    /// The clerk action of the typical utterance.
    pub source: SourceRef,
    /// Members (clerk utterances) in the cluster.
    pub size: usize,
    /// Mean pairwise cosine of the members' meaning vectors.
    pub coherence: f32,
    /// False for clusters too incoherent to speak; an action in such a
    /// cluster becomes a move-only action.
    pub speakable: bool,
    /// The members' mean meaning direction (clerk LSA ⊕ keywords, unit
    /// length): how a clerk utterance heard later is assigned to the
    /// cluster, for the session memory.
    pub centroid: Vec<f32>,
    /// The typical of the members that answered a customer's action, and
    /// of those said after a customer yield: the same fact is said as an
    /// answer ("14 kilograms") and proactively ("it is also only 14
    /// kilograms"); `None` where the cluster was never said so.
    pub on_customer: Option<Wording>,
    /// The typical of the members said after a customer yield.
    pub on_yield: Option<Wording>,
    /// Clerks of the training data rarely say it twice in one visit: a
    /// fact, never repeated once the session has it.
    pub fact: bool,
    /// The wordings of the members said at each product (the target of
    /// their formation), sorted by product: one cluster holds one fact
    /// across products ("it weighs 302 grams" at one camera, "304 grams"
    /// at the next), so the wording said at the camera at hand names that
    /// camera and its value, not another's.
    pub by_product: Vec<ProductWording>,
    /// Every member said as an answer, with what it answered: the answer
    /// whose customer utterance is nearest the one heard is said (see
    /// [`SpeechCluster::answer_like`]).
    pub answers: Vec<AnswerWording>,
    /// The share of its members (said at a product) that were the first
    /// thing the clerk said on its own initiative (after a yield or a
    /// customer's silent move) at that product in the visit: clerks
    /// present a product before they describe it, so a cluster that
    /// seldom comes first is not said, on the robot's own initiative,
    /// about a product the visit has not presented. Counting every
    /// utterance instead marks greetings (said where the customer walks
    /// in) and first answers, and misses the presentation itself, which
    /// often follows an answer.
    pub opens: f32,
    /// The share of its members that were the last thing the clerk said
    /// in their visit: once the robot has said a cluster that closes
    /// visits, a customer who lingers in silence is left alone.
    pub closes: f32,
}

/// A member said in answer to a customer utterance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnswerWording {
    /// What was said.
    pub wording: Wording,
    /// The product of the reply's target formation.
    pub product: Option<String>,
    /// The customer utterance it answered, as the answer model's
    /// retrieval vector (sorted `(term, weight)`, unit length).
    pub asked: Vec<(u32, f32)>,
    /// It names another product than its own (a comparison; see
    /// [`super::answer_form`]).
    pub compares: bool,
}

/// A cluster's wordings at one product, per context as in
/// [`SpeechCluster::on_customer`] and [`SpeechCluster::on_yield`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ProductWording {
    /// The product's id in the catalog.
    pub product: String,
    /// Said there in answer to a customer's action.
    pub on_customer: Option<Wording>,
    /// Said there after a customer yield.
    pub on_yield: Option<Wording>,
}

impl SpeechCluster {
    /// What to say at `product` in a context: the members' wording at that
    /// product in that context, else the cluster's wording of that context
    /// (the form of the trigger outweighs the product: an answer said
    /// after a pause reads as a non sequitur), else the wording at that
    /// product in the other context, else the typical.
    pub fn wording_at<'a>(
        &'a self,
        product: Option<&str>,
        after_yield: bool,
    ) -> (&'a str, &'a SourceRef) {
        let at = product.and_then(|p| {
            self.by_product
                .binary_search_by(|w| w.product.as_str().cmp(p))
                .ok()
                .map(|i| &self.by_product[i])
        });
        let of = |w: &'a ProductWording, yielded: bool| {
            if yielded {
                w.on_yield.as_ref()
            } else {
                w.on_customer.as_ref()
            }
        };
        let context = if after_yield {
            self.on_yield.as_ref()
        } else {
            self.on_customer.as_ref()
        };
        let pick = at
            .and_then(|w| of(w, after_yield))
            .or(context)
            .or_else(|| at.and_then(|w| of(w, !after_yield)));
        match pick {
            Some(w) => (&w.text, &w.source),
            None => (&self.typical, &self.source),
        }
    }

    /// The member that answered the customer utterance most like `asked`
    /// (a retrieval vector) at `product`, when one did at all (a cosine
    /// above 0): a cluster holds one fact in its answer and its comparison
    /// forms, and in the forms several clerks give it, and which one fits
    /// is what the customer asked ("how is the screen" or "how is its
    /// screen next to the nikon"). Members at another product are used
    /// when none was said at this one.
    pub fn answer_like(&self, product: Option<&str>, asked: &[(u32, f32)]) -> Option<&Wording> {
        self.answer_of_form(product, asked, None)
            .map(|a| &a.wording)
    }

    /// [`Self::answer_like`] with each member's cosine times the
    /// probability of its form (`compares`: that the answer asked for is
    /// a comparison, [`AnswerWording::compares`]): the nearest asker
    /// alone reads the fact the customer asked for, and their words
    /// "compared to", said before every fact, hardly move it; where the
    /// form is in doubt the nearest asker still decides.
    pub fn answer_of_form(
        &self,
        product: Option<&str>,
        asked: &[(u32, f32)],
        compares: Option<f32>,
    ) -> Option<&AnswerWording> {
        let at: Vec<&AnswerWording> = self
            .answers
            .iter()
            .filter(|a| a.product.as_deref() == product)
            .collect();
        let pool: Vec<&AnswerWording> = if at.is_empty() {
            self.answers.iter().collect()
        } else {
            at
        };
        let form = |a: &AnswerWording| match compares {
            None => 1.0,
            Some(q) if a.compares => q,
            Some(q) => 1.0 - q,
        };
        pool.into_iter()
            .map(|a| (super::answer_retrieval::dot(&a.asked, asked), a))
            .filter(|(s, _)| *s > 0.0)
            .map(|(s, a)| (s * form(a), a))
            .fold(
                None,
                |best: Option<(f32, &AnswerWording)>, (s, a)| match best {
                    Some((b, _)) if b >= s => best,
                    _ => Some((s, a)),
                },
            )
            .map(|(_, a)| a)
    }

    /// What to say in a context: the wording of that trigger, else the
    /// cluster's typical.
    pub fn wording(&self, after_yield: bool) -> (&str, &SourceRef) {
        let w = if after_yield {
            self.on_yield.as_ref()
        } else {
            self.on_customer.as_ref()
        };
        match w {
            Some(w) => (&w.text, &w.source),
            None => (&self.typical, &self.source),
        }
    }
}

/// What the robot does for one class.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct RobotAction {
    /// Index into [`ActionSpace::clusters`], `None` for a move-only action.
    pub cluster: Option<u32>,
    /// Where the robot goes (or stays) while it acts.
    pub target: FormationKey,
}

/// A target formation in an orderable form.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct FormationKey {
    /// The formation kind's name in the record (`present_object`, ...).
    pub kind: String,
    /// The landmark or product it is formed at, if any.
    pub target: Option<String>,
}

impl From<&Formation> for FormationKey {
    fn from(f: &Formation) -> Self {
        Self {
            kind: f.kind.as_str().to_owned(),
            target: f.target.clone(),
        }
    }
}

impl FormationKey {
    /// The record's formation for this key (an unknown kind reads as none).
    pub fn to_formation(&self) -> Formation {
        use hri_shared::record::FormationKind;
        let kind = FormationKind::ALL
            .into_iter()
            .find(|k| k.as_str() == self.kind)
            .unwrap_or(FormationKind::None);
        Formation {
            kind,
            target: self.target.clone(),
        }
    }
}

/// Classes: 0 is "no action", class `c > 0` is `actions[c - 1]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ActionSpace {
    /// The speech clusters robot actions speak from.
    pub clusters: Vec<SpeechCluster>,
    /// The robot actions, sorted; class `c > 0` is `actions[c - 1]`.
    pub actions: Vec<RobotAction>,
}

/// The class of doing nothing: the robot waits for the customer.
pub const NO_ACTION: u32 = 0;

impl ActionSpace {
    /// Classes, "no action" included: the predictors' output width.
    pub fn classes(&self) -> usize {
        self.actions.len() + 1
    }

    /// The action of `class`; `None` for "no action" and unknown classes.
    pub fn action(&self, class: u32) -> Option<&RobotAction> {
        (class as usize)
            .checked_sub(1)
            .and_then(|i| self.actions.get(i))
    }

    /// Builds the classes from every (cluster, target formation) seen;
    /// sorted, so the same data always numbers classes the same way.
    pub fn from_actions(
        clusters: Vec<SpeechCluster>,
        seen: impl IntoIterator<Item = RobotAction>,
    ) -> Self {
        let mut set: Vec<RobotAction> = seen.into_iter().collect();
        set.sort();
        set.dedup();
        Self {
            clusters,
            actions: set,
        }
    }

    /// The class of `action`, `None` when it was never seen in training.
    pub fn class_of(&self, action: &RobotAction) -> Option<u32> {
        self.actions
            .binary_search(action)
            .ok()
            .map(|i| i as u32 + 1)
    }
}

/// The target formation of the clerk action `i`: the record's, or if
/// unknown, the formation at the next action (where the move ended up).
pub fn target_formation(session: &Session, i: usize) -> Formation {
    let a = &session.actions[i];
    if let Some(f) = &a.target_formation {
        return f.clone();
    }
    if a.moved
        && let Some(next) = session.actions[i + 1..]
            .iter()
            .find(|n| !n.shopkeeper.is_moving())
    {
        return next.formation.clone();
    }
    a.formation.clone()
}
