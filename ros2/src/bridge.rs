//! The running bridge: one Zenoh session, one ROS 2 node. hri commands
//! (`<p>/<store>/<robot>/cmd/*`) go out as standard ROS 2 messages; a
//! people tracker's frames and the robot's pose and speech-done come in
//! and are republished on hri's own keys (sensor tracks, feedback), and so
//! do REP-155's persons and voices (`hri_msgs`, [`crate::humans`]): tracks
//! and utterances.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use hri_shared::command::RobotCommand;
use hri_shared::feedback::{FeedbackEvent, RobotFeedback};
use hri_shared::keys::Keys;
use hri_shared::sensor::SensorMessage;
use tokio::sync::watch;
use zenoh::Session;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Publisher;
use zenoh::qos::CongestionControl;

use crate::cdr;
use crate::graph::{Direction, Node, attachment, gid_of, topic_key};
use crate::humans::Humans;
use crate::msgs::{
    IdsList, LiveSpeech, LiveSpeechCore, People, PointStamped, PoseStamped, RosMessage, StringMsg,
    TfMessage,
};
use crate::translate::{Outgoing, command_to_ros, people_to_tracks, pose_to_feedback};
use crate::type_hash::MissingType;

/// The ROS 2 topics of one robot (absolute names).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topics {
    /// Out, `geometry_msgs/msg/PoseStamped`: `go_to` goals.
    pub goal: String,
    /// Out, `std_msgs/msg/String`: sentences to say.
    pub say: String,
    /// Out, `geometry_msgs/msg/PointStamped`: where to point.
    pub point: String,
    /// In, `people_msgs/msg/People`: the shop's people tracker.
    pub tracks: String,
    /// In, `geometry_msgs/msg/PoseStamped`: the robot's localisation.
    pub robot_pose: String,
    /// In, `std_msgs/msg/String`: the robot finished speaking.
    pub speech_done: String,
}

impl Topics {
    /// `<ns>/goal`, `<ns>/say`, `<ns>/point_target`, `<ns>/tracks`,
    /// `<ns>/robot_pose`, `<ns>/speech_done`.
    pub fn under(ns: &str) -> Self {
        let ns = format!("/{}", ns.trim_matches('/'));
        let ns = ns.trim_end_matches('/');
        let t = |name: &str| format!("{ns}/{name}");
        Self {
            goal: t("goal"),
            say: t("say"),
            point: t("point_target"),
            tracks: t("tracks"),
            robot_pose: t("robot_pose"),
            speech_done: t("speech_done"),
        }
    }
}

/// What the bridge joins.
#[derive(Debug, Clone)]
pub struct BridgeConfig {
    /// hri's key prefix.
    pub keys: Keys,
    /// The store id.
    pub store: String,
    /// The robot id.
    pub robot: String,
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    /// The ROS 2 node name the bridge appears as.
    pub node: String,
    /// Its topics.
    pub topics: Topics,
}

/// Messages through the bridge since it started.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BridgeCounts {
    /// hri commands turned into ROS 2 messages.
    pub commands: u64,
    /// Tracker frames republished as hri tracks.
    pub tracks: u64,
    /// Pose and speech-done reports republished as hri feedback.
    pub feedback: u64,
    /// REP-155 final recognition results republished as hri speech.
    pub speech: u64,
    /// Input that did not decode (logged with the reason).
    pub skipped: u64,
}

#[derive(Default)]
struct Counters {
    commands: AtomicU64,
    tracks: AtomicU64,
    feedback: AtomicU64,
    speech: AtomicU64,
    skipped: AtomicU64,
}

/// REP-155's topics (absolute: ROS4HRI nodes publish them at the root).
pub mod rep155 {
    /// `hri_msgs/msg/IdsList` of the persons tracked now.
    pub const TRACKED: &str = "/humans/persons/tracked";
    /// `tf2_msgs/msg/TFMessage`; persons are frames `person_<id>`.
    pub const TF: &str = "/tf";
    /// `std_msgs/msg/String`, for every person: its voice's id.
    pub const VOICE_ID: &str = "/humans/persons/*/voice_id";
    /// `hri_msgs/msg/LiveSpeech`, for every voice.
    pub const SPEECH: &str = "/humans/voices/*/speech";
}

/// The `<id>` of a REP-155 per-person or per-voice topic in a data key
/// `<domain>/humans/<kind>/<id>/...`.
fn rep155_id(key: &str) -> Option<&str> {
    key.split('/').nth(3).filter(|id| !id.is_empty())
}

/// Why the bridge could not start.
#[derive(Debug, thiserror::Error)]
pub enum BridgeError {
    /// A store or robot id that cannot be in a key.
    #[error(transparent)]
    Id(#[from] hri_shared::ids::IdError),
    /// A type description is incomplete (a bug in this crate).
    #[error(transparent)]
    Type(#[from] MissingType),
    /// Zenoh refused a declaration.
    #[error("declaring {what}: {source}")]
    Zenoh {
        /// The key or token.
        what: String,
        /// Zenoh's reason.
        source: zenoh::Error,
    },
}

/// A ROS 2 publisher: its data key, liveliness token and attachment state.
struct RosPublisher {
    publisher: Publisher<'static>,
    gid: [u8; 16],
    seq: i64,
    _token: LivelinessToken,
}

impl RosPublisher {
    async fn put(&mut self, payload: Vec<u8>) {
        self.seq += 1;
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as i64);
        if let Err(e) = self
            .publisher
            .put(payload)
            .attachment(attachment(self.seq, now, &self.gid))
            .await
        {
            tracing::warn!("ROS 2 message not sent: {e}");
        }
    }
}

/// A running bridge; [`Bridge::stop`] undeclares it from the graph.
pub struct Bridge {
    counters: Arc<Counters>,
    stop: watch::Sender<bool>,
    task: tokio::task::JoinHandle<()>,
}

fn zerr(what: &str) -> impl FnOnce(zenoh::Error) -> BridgeError + '_ {
    move |source| BridgeError::Zenoh {
        what: what.to_owned(),
        source,
    }
}

impl Bridge {
    /// Declares the node, its endpoints and the hri subscriptions, then
    /// relays until stopped.
    pub async fn start(session: &Session, cfg: BridgeConfig) -> Result<Self, BridgeError> {
        let node = Node {
            domain: cfg.domain,
            zid: session.zid().to_string(),
            id: 0,
            namespace: "/".to_owned(),
            name: cfg.node.clone(),
        };
        let node_token = session
            .liveliness()
            .declare_token(node.token())
            .await
            .map_err(zerr("the node token"))?;
        let mut eid = 0;
        let mut publisher = async |topic: &str, ty, hash: String| {
            eid += 1;
            let token_key = node.endpoint_token(eid, Direction::Publisher, topic, &ty, &hash);
            let key = topic_key(node.domain, topic, &ty, &hash);
            let publisher = session
                .declare_publisher(key.clone())
                .congestion_control(CongestionControl::Block)
                .await
                .map_err(zerr(&key))?;
            let token = session
                .liveliness()
                .declare_token(token_key.clone())
                .await
                .map_err(zerr(&token_key))?;
            Ok::<_, BridgeError>(RosPublisher {
                publisher,
                gid: gid_of(&token_key),
                seq: 0,
                _token: token,
            })
        };
        let mut goal = publisher(
            &cfg.topics.goal,
            PoseStamped::TYPE,
            PoseStamped::type_hash()?,
        )
        .await?;
        let mut say = publisher(&cfg.topics.say, StringMsg::TYPE, StringMsg::type_hash()?).await?;
        let mut point = publisher(
            &cfg.topics.point,
            PointStamped::TYPE,
            PointStamped::type_hash()?,
        )
        .await?;
        let mut tokens = vec![node_token];
        let mut subscriber = async |topic: &str, ty, hash: String| {
            eid += 1;
            let token_key = node.endpoint_token(eid, Direction::Subscription, topic, &ty, &hash);
            // Any hash: a publisher of an older distribution (no hashes)
            // still reaches us; the token announces ours.
            let key = topic_key(node.domain, topic, &ty, "*");
            let sub = session
                .declare_subscriber(key.clone())
                .await
                .map_err(zerr(&key))?;
            tokens.push(
                session
                    .liveliness()
                    .declare_token(token_key.clone())
                    .await
                    .map_err(zerr(&token_key))?,
            );
            Ok::<_, BridgeError>(sub)
        };
        let tracks_in = subscriber(&cfg.topics.tracks, People::TYPE, People::type_hash()?).await?;
        let pose_in = subscriber(
            &cfg.topics.robot_pose,
            PoseStamped::TYPE,
            PoseStamped::type_hash()?,
        )
        .await?;
        let done_in = subscriber(
            &cfg.topics.speech_done,
            StringMsg::TYPE,
            StringMsg::type_hash()?,
        )
        .await?;
        let persons_in = subscriber(rep155::TRACKED, IdsList::TYPE, IdsList::type_hash()?).await?;
        let tf_in = subscriber(rep155::TF, TfMessage::TYPE, TfMessage::type_hash()?).await?;
        // One topic per person or voice: a wildcard subscription, which
        // no liveliness token can name (a token's topic is one chunk), so
        // these two are not in `ros2 topic info`; their data still arrive.
        let wildcard = async |topic: &str, ty: crate::type_hash::TypeDescription| {
            let key = topic_key(node.domain, topic, &ty, "*");
            session
                .declare_subscriber(key.clone())
                .await
                .map_err(zerr(&key))
        };
        let voice_ids_in = wildcard(rep155::VOICE_ID, StringMsg::TYPE).await?;
        let speech_in = wildcard(rep155::SPEECH, LiveSpeech::TYPE).await?;
        let speech_key = cfg.keys.sensors(&cfg.store, "speech")?;
        let speech_out = session
            .declare_publisher(speech_key.clone())
            .congestion_control(CongestionControl::Block)
            .await
            .map_err(zerr(&speech_key))?;
        let cmd_key = format!("{}/{}/{}/cmd/*", cfg.keys.prefix(), cfg.store, cfg.robot);
        // Checks the ids the wildcard key was built from.
        cfg.keys.cmd(&cfg.store, &cfg.robot, "say")?;
        let commands = session
            .declare_subscriber(cmd_key.clone())
            .await
            .map_err(zerr(&cmd_key))?;
        let tracks_key = cfg.keys.sensors(&cfg.store, "tracks")?;
        let feedback_key = cfg.keys.feedback(&cfg.store, &cfg.robot)?;
        let tracks_out = session
            .declare_publisher(tracks_key.clone())
            .await
            .map_err(zerr(&tracks_key))?;
        let feedback_out = session
            .declare_publisher(feedback_key.clone())
            .congestion_control(CongestionControl::Block)
            .await
            .map_err(zerr(&feedback_key))?;
        let counters = Arc::new(Counters::default());
        let c = counters.clone();
        let (stop, mut stopped) = watch::channel(false);
        let task = tokio::spawn(async move {
            let _tokens = tokens;
            let mut humans = Humans::default();
            let skip = |what: &str, e: &dyn std::fmt::Display| {
                tracing::warn!("skipped {what}: {e}");
                c.skipped.fetch_add(1, Ordering::Relaxed);
            };
            loop {
                tokio::select! {
                    _ = async { let _ = stopped.wait_for(|s| *s).await; } => break,
                    s = commands.recv_async() => {
                        let Ok(s) = s else { break };
                        let cmd = match RobotCommand::from_json(&s.payload().to_bytes()) {
                            Ok(c) => c,
                            Err(e) => { skip(s.key_expr().as_str(), &e); continue }
                        };
                        for m in command_to_ros(&cmd) {
                            match m {
                                Outgoing::Goal(g) => goal.put(cdr::encode(&g)).await,
                                Outgoing::Say(t) => say.put(cdr::encode(&t)).await,
                                Outgoing::PointAt(p) => point.put(cdr::encode(&p)).await,
                            }
                        }
                        c.commands.fetch_add(1, Ordering::Relaxed);
                    }
                    s = tracks_in.recv_async() => {
                        let Ok(s) = s else { break };
                        let frame = cdr::decode::<People>(&s.payload().to_bytes())
                            .map_err(|e| e.to_string())
                            .and_then(|p| people_to_tracks(&p));
                        match frame {
                            Ok(f) => {
                                let body = SensorMessage::Tracks(f).to_json();
                                if let Err(e) = tracks_out.put(body).await {
                                    tracing::warn!("tracks not republished: {e}");
                                }
                                c.tracks.fetch_add(1, Ordering::Relaxed);
                            }
                            Err(e) => skip(s.key_expr().as_str(), &e),
                        }
                    }
                    s = persons_in.recv_async() => {
                        let Ok(s) = s else { break };
                        match cdr::decode::<IdsList>(&s.payload().to_bytes()) {
                            Ok(l) => {
                                let body = SensorMessage::Tracks(humans.tracked(&l)).to_json();
                                if let Err(e) = tracks_out.put(body).await {
                                    tracing::warn!("tracks not republished: {e}");
                                }
                                c.tracks.fetch_add(1, Ordering::Relaxed);
                            }
                            Err(e) => skip(s.key_expr().as_str(), &e),
                        }
                    }
                    s = tf_in.recv_async() => {
                        let Ok(s) = s else { break };
                        match cdr::decode::<TfMessage>(&s.payload().to_bytes()) {
                            Ok(m) => {
                                for why in humans.tf(&m) {
                                    skip(s.key_expr().as_str(), &why);
                                }
                            }
                            Err(e) => skip(s.key_expr().as_str(), &e),
                        }
                    }
                    s = voice_ids_in.recv_async() => {
                        let Ok(s) = s else { break };
                        let key = s.key_expr().as_str();
                        match (rep155_id(key), cdr::decode::<StringMsg>(&s.payload().to_bytes())) {
                            (Some(person), Ok(v)) => humans.voice_id(person, &v.data),
                            (None, _) => skip(key, &"no person id in the key"),
                            (_, Err(e)) => skip(key, &e),
                        }
                    }
                    s = speech_in.recv_async() => {
                        let Ok(s) = s else { break };
                        let key = s.key_expr().as_str();
                        match (rep155_id(key), cdr::decode::<LiveSpeechCore>(&s.payload().to_bytes())) {
                            (Some(voice), Ok(r)) => {
                                if let Some(u) = humans.speech(voice, &r) {
                                    if let Err(e) = speech_out.put(SensorMessage::Speech(u).to_json()).await {
                                        tracing::warn!("speech not republished: {e}");
                                    }
                                    c.speech.fetch_add(1, Ordering::Relaxed);
                                }
                            }
                            (None, _) => skip(key, &"no voice id in the key"),
                            (_, Err(e)) => skip(key, &e),
                        }
                    }
                    s = pose_in.recv_async() => {
                        let Ok(s) = s else { break };
                        match cdr::decode::<PoseStamped>(&s.payload().to_bytes()) {
                            Ok(p) => {
                                if let Err(e) = feedback_out.put(pose_to_feedback(&p).to_json()).await {
                                    tracing::warn!("pose feedback not sent: {e}");
                                }
                                c.feedback.fetch_add(1, Ordering::Relaxed);
                            }
                            Err(e) => skip(s.key_expr().as_str(), &e),
                        }
                    }
                    s = done_in.recv_async() => {
                        let Ok(s) = s else { break };
                        match cdr::decode::<StringMsg>(&s.payload().to_bytes()) {
                            Ok(_) => {
                                // std_msgs/String has no stamp: the bridge's clock.
                                let t = SystemTime::now()
                                    .duration_since(UNIX_EPOCH)
                                    .map_or(0.0, |d| d.as_secs_f64());
                                let f = RobotFeedback::new(t, FeedbackEvent::SpeechDone);
                                if let Err(e) = feedback_out.put(f.to_json()).await {
                                    tracing::warn!("speech feedback not sent: {e}");
                                }
                                c.feedback.fetch_add(1, Ordering::Relaxed);
                            }
                            Err(e) => skip(s.key_expr().as_str(), &e),
                        }
                    }
                }
            }
        });
        Ok(Self {
            counters,
            stop,
            task,
        })
    }

    /// What went through so far.
    pub fn counts(&self) -> BridgeCounts {
        Self::snapshot(&self.counters)
    }

    fn snapshot(c: &Counters) -> BridgeCounts {
        BridgeCounts {
            commands: c.commands.load(Ordering::Relaxed),
            tracks: c.tracks.load(Ordering::Relaxed),
            feedback: c.feedback.load(Ordering::Relaxed),
            speech: c.speech.load(Ordering::Relaxed),
            skipped: c.skipped.load(Ordering::Relaxed),
        }
    }

    /// Stops relaying and withdraws the node from the ROS 2 graph.
    pub async fn stop(self) -> BridgeCounts {
        let _ = self.stop.send(true);
        let Self { counters, task, .. } = self;
        let _ = task.await;
        Bridge::snapshot(&counters)
    }
}
