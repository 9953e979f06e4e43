//! The agent as a process: a source feeds [`Agent`]; its commands go out
//! on `<prefix>/<store>/<robot>/cmd/<verb>`, its records into the durable
//! outbox that the uplink drains; the model receiver's bundles are
//! installed between two messages; the status queryable and liveliness
//! token show it on the fleet. Without a Zenoh session it runs offline:
//! records wait in the outbox for the next run.

use std::collections::{BTreeMap, VecDeque};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use hri_shared::command::RobotCommand;
use hri_shared::keys::Keys;
use tokio::sync::{mpsc, watch};
use zenoh::qos::CongestionControl;

use super::{Agent, AgentStats, Produced};
use crate::log::ClosingLog;
use crate::models::{Installed, ModelReceiver, ReceiverConfig};
use crate::outbox::Outbox;
use crate::source::{Source, SourceEnd};
use crate::status::{StatusBoard, StatusServer, contested};
use crate::uplink::{Uplink, UplinkConfig, UplinkStatus};

/// How the agent reaches the fleet and its disk.
pub struct Wiring {
    /// `None`: offline; commands go nowhere, records stay in the outbox.
    pub session: Option<zenoh::Session>,
    /// The key layout under the fleet's prefix.
    pub keys: Keys,
    /// The durable queue of finished records; `None` keeps no records.
    pub outbox: Option<Outbox>,
    /// Where the model receiver keeps the last good bundles; `None`: no
    /// receiver (a fixed model).
    pub models_dir: Option<PathBuf>,
    /// How records are sent and retried.
    pub uplink: UplinkConfig,
    /// How often the receiver asks for the rollout when it missed one.
    pub model_poll: Duration,
    /// After the source ends, wait this long for the outbox to drain.
    pub drain: Duration,
    /// The learner keys the receiver accepts signatures from.
    pub trust: hri_shared::signing::Trust,
    /// The largest bundle the receiver accepts.
    pub bundle_bytes: u64,
}

/// How long after its status is up an agent asks who else answers under
/// its identity: routing a new queryable through a router takes well under
/// a second on a shop's network.
const TWIN_SETTLE: Duration = Duration::from_secs(1);
/// Two agents up within this of each other started "at once" and are told
/// apart by instance rather than by age (wider than TWIN_SETTLE plus the
/// query's time, so both sides see the same case).
const TWIN_YOUNG: Duration = Duration::from_secs(10);

/// Wall-clock processing times, microseconds, for the benchmark and the
/// console: from the agent taking a message to its decisions made, and
/// to its commands published (the learned delay is between the two and
/// not in either).
#[derive(Debug, Clone, Default)]
pub struct Latencies {
    /// Message taken to decisions made, one sample per message that decided.
    pub decide_us: Vec<u32>,
    /// Message taken to its commands published.
    pub command_us: Vec<u32>,
}

impl Latencies {
    /// The `q`-quantile (0..=1) of a sample, `None` when empty.
    pub fn quantile(v: &[u32], q: f64) -> Option<u32> {
        if v.is_empty() {
            return None;
        }
        let mut s = v.to_vec();
        s.sort_unstable();
        let i = ((s.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
        Some(s[i])
    }
}

/// What a finished agent run did, for the console and `--json`.
#[derive(Debug)]
pub struct AgentReport {
    /// The agent core's counts.
    pub stats: AgentStats,
    /// Sensor messages accepted and skipped (malformed), over all sources.
    pub accepted: u64,
    /// Sensor messages the sanitizer skipped (malformed), by any source.
    pub skipped: u64,
    /// How the last source ended.
    pub end: Option<SourceEnd>,
    /// The uplink's last status, `None` when offline.
    pub uplink: Option<UplinkStatus>,
    /// Records still queued at the end, `None` without an outbox.
    pub outbox_depth: Option<usize>,
    /// The model installed at the end.
    pub model_version: Option<String>,
    /// Processing times.
    pub latencies: Latencies,
    /// The visit logs written, in order.
    pub logs: Vec<PathBuf>,
    /// Visit logs found unfinished at start and what was kept of each.
    pub recovered: Vec<super::recover::LogRecovery>,
    /// Another agent that keeps this store and robot id: this one stopped
    /// soon after it started ([`contested`]).
    pub contested: Option<hri_shared::status::RobotStatus>,
}

struct Out {
    session: Option<zenoh::Session>,
    publishers: BTreeMap<&'static str, zenoh::pubsub::Publisher<'static>>,
    keys: Keys,
    store: String,
    robot: String,
    outbox: Option<Outbox>,
    board: Arc<StatusBoard>,
    logs: Vec<PathBuf>,
    /// Visit logs their writers are finishing, oldest first: the loop
    /// does not wait for a log's last chunks, footer and fsyncs.
    closing: VecDeque<Pending>,
    latencies: Latencies,
}

/// A visit log on its way into [`AgentReport::logs`], in visit order.
enum Pending {
    Closing(ClosingLog),
    Closed(PathBuf),
}

impl Out {
    async fn publish(&mut self, c: &RobotCommand) {
        let Some(session) = &self.session else { return };
        let verb = c.body.verb();
        if !self.publishers.contains_key(verb) {
            let key = match self.keys.cmd(&self.store, &self.robot, verb) {
                Ok(k) => k,
                Err(e) => {
                    tracing::warn!("command key: {e}");
                    return;
                }
            };
            // Commands are few and matter: block rather than drop, and
            // skip batching so a command leaves at once.
            match session
                .declare_publisher(key)
                .congestion_control(CongestionControl::Block)
                .express(true)
                .await
            {
                Ok(p) => {
                    self.publishers.insert(verb, p);
                }
                Err(e) => {
                    tracing::warn!("declaring the {verb} publisher: {e}");
                    return;
                }
            }
        }
        if let Some(p) = self.publishers.get(verb) {
            match p.put(c.to_json()).await {
                Ok(()) => metrics::counter!(crate::metrics::COMMANDS, "verb" => verb).increment(1),
                Err(e) => tracing::warn!("command {} not sent: {e}", c.seq),
            }
        }
    }

    async fn take(
        &mut self,
        mut p: Produced,
        started: Instant,
        before: AgentStats,
        after: AgentStats,
    ) {
        if !p.decisions.is_empty() {
            self.latencies.decide_us.push(micros(started));
        }
        let decided = after.decisions - before.decisions;
        crate::metrics::decided(decided, started.elapsed().as_secs_f64());
        for c in &p.commands {
            self.publish(c).await;
        }
        if !p.commands.is_empty() {
            self.latencies.command_us.push(micros(started));
        }
        for _ in before.decisions..after.decisions {
            self.board.decided();
        }
        for _ in before.predict_errors..after.predict_errors {
            self.board.failed();
        }
        if let Some(rec) = &p.record
            && let Some(ob) = &self.outbox
        {
            if let Err(e) = ob.push_session(&self.keys, &self.robot, rec) {
                // The visit's MCAP still holds everything; say so loudly.
                tracing::error!("record {} not queued: {e}", rec.header.session);
                self.board.failed();
            }
            self.board.set_outbox_depth(ob.depth());
        }
        // The record is durable (or failed loudly): now the log may say
        // the visit is finished.
        if let Some(l) = p.open_log.take() {
            self.closing
                .push_back(Pending::Closing(l.close_in_background()));
        }
        self.closing.extend(p.log.map(Pending::Closed));
        self.reap(false);
    }

    /// Moves the finished logs at the front of the queue to `logs` (all of
    /// them, waiting, when `wait`).
    fn reap(&mut self, wait: bool) {
        while let Some(front) = self.closing.front() {
            if !wait && matches!(front, Pending::Closing(c) if !c.is_finished()) {
                return;
            }
            let closed = match self.closing.pop_front() {
                Some(Pending::Closing(c)) => c.wait(),
                Some(Pending::Closed(path)) => Ok(path),
                None => return,
            };
            match closed {
                Ok(path) => self.logs.push(path),
                Err(e) => {
                    tracing::warn!("{e}");
                    self.board.failed();
                }
            }
        }
    }
}

fn micros(t: Instant) -> u32 {
    t.elapsed().as_micros().min(u32::MAX as u128) as u32
}

/// Runs `agent` on `sources`, one after the other, until the last ends or
/// `stop` turns true.
pub async fn run(
    mut agent: Agent,
    sources: Vec<Source>,
    w: Wiring,
    mut stop: watch::Receiver<bool>,
) -> AgentReport {
    // Before any new visit: what a crash left behind.
    let recovered = agent.recover_logs();
    let store = agent.store().store.clone();
    let robot = agent.robot().to_owned();
    let board = StatusBoard::new(&store, &robot);
    board.set_mode(agent.mode_label());
    board.set_model_version(agent.model_version());
    if let Some(ob) = &w.outbox {
        board.set_outbox_depth(ob.depth());
    }
    let mut status = None;
    let mut uplink = None;
    let mut receiver = None;
    let (model_tx, mut models) = mpsc::channel::<Installed>(4);
    // Filled once, shortly after start, if another agent keeps this identity.
    let (twin_tx, mut twin_rx) = watch::channel(None);
    let mut twin_check = None;
    if let Some(session) = &w.session {
        match StatusServer::start(session, &w.keys, board.clone()).await {
            Ok(s) => status = Some(s),
            Err(e) => tracing::warn!("status not served: {e}"),
        }
        if status.is_some() {
            let (board, session, keys) = (board.clone(), session.clone(), w.keys.clone());
            twin_check = Some(tokio::spawn(async move {
                // Long enough for the token and queryable to be routed.
                tokio::time::sleep(TWIN_SETTLE).await;
                match contested(&session, &keys, &board, TWIN_YOUNG, TWIN_SETTLE * 3).await {
                    Ok(Some(other)) => {
                        let _ = twin_tx.send(Some(other));
                    }
                    Ok(None) => {}
                    Err(e) => tracing::warn!("could not check for a twin: {e}"),
                }
            }));
        }
        if let Some(ob) = &w.outbox {
            uplink = Some(Uplink::spawn(session.clone(), ob.clone(), w.uplink.clone()).0);
        }
        if let Some(dir) = &w.models_dir {
            let mut cfg = ReceiverConfig::new(&store, &robot, dir, w.trust.clone());
            cfg.poll = w.model_poll;
            cfg.max_bundle_bytes = w.bundle_bytes;
            let current = agent.model_version().map(str::to_owned);
            receiver = Some(ModelReceiver::spawn(
                session.clone(),
                w.keys.clone(),
                cfg,
                current,
                model_tx,
            ));
        }
    }
    let mut out = Out {
        session: w.session.clone(),
        publishers: BTreeMap::new(),
        keys: w.keys.clone(),
        store,
        robot,
        outbox: w.outbox.clone(),
        board: board.clone(),
        logs: Vec::new(),
        closing: VecDeque::new(),
        latencies: Latencies::default(),
    };
    // The robot's own reports, when it sends any (the ROS 2 bridge does).
    let mut feedback = match (&w.session, w.keys.feedback(&out.store, &out.robot)) {
        (Some(session), Ok(key)) => match session.declare_subscriber(key).await {
            Ok(s) => Some(s),
            Err(e) => {
                tracing::warn!("robot feedback not subscribed: {e}");
                None
            }
        },
        _ => None,
    };
    let (mut accepted, mut skipped, mut end) = (0, 0, None);
    let mut stopped = false;
    // The uplink drains the outbox on its own: the status follows it.
    let mut refresh = tokio::time::interval(Duration::from_secs(1));
    for source in sources {
        if stopped {
            break;
        }
        let (mut rx, counters, task) = source.spawn(1024);
        let mut seen = crate::metrics::InputsSeen::default();
        loop {
            tokio::select! {
                biased;
                _ = async { let _ = stop.wait_for(|s| *s).await; } => { stopped = true; break }
                // The check's sender is dropped when it found no twin:
                // that is no reason to stop.
                Ok(()) = async { twin_rx.wait_for(Option::is_some).await.map(|_| ()) } => {
                    tracing::error!("another agent keeps this store and robot id: stopping");
                    stopped = true;
                    break
                }
                Some(inst) = models.recv() => {
                    tracing::info!("model {} installed", inst.manifest.version);
                    agent.install(inst.manifest.version, inst.runtime);
                    metrics::counter!(crate::metrics::MODELS_INSTALLED).increment(1);
                    board.set_model_version(agent.model_version());
                    board.set_mode(agent.mode_label());
                }
                Some(s) = async {
                    match &feedback {
                        Some(sub) => Some(sub.recv_async().await),
                        None => None,
                    }
                } => match s {
                    Ok(s) => match hri_shared::feedback::RobotFeedback::from_json(&s.payload().to_bytes()) {
                        Ok(f) => agent.feedback(&f),
                        Err(e) => tracing::warn!("robot feedback skipped: {e}"),
                    },
                    Err(_) => feedback = None,
                },
                _ = refresh.tick() => {
                    seen.update(&counters.snapshot());
                    if let Some(ob) = &w.outbox {
                        board.set_outbox_depth(ob.depth());
                    }
                }
                m = rx.recv() => {
                    let Some(m) = m else { break };
                    let started = Instant::now();
                    let before = agent.stats;
                    let p = agent.handle(&m);
                    let after = agent.stats;
                    out.take(p, started, before, after).await;
                }
            }
        }
        drop(rx);
        end = match task.await {
            Ok(Ok((e, _))) => Some(e),
            Ok(Err(e)) => {
                tracing::warn!("source failed: {e}");
                None
            }
            Err(_) => None,
        };
        let c = counters.snapshot();
        seen.update(&c);
        accepted += c.total_accepted();
        skipped += c.total_skipped();
    }
    let before = agent.stats;
    let p = agent.close();
    let after = agent.stats;
    out.take(p, Instant::now(), before, after).await;
    out.reap(true);
    // On a stop the records are safe on disk: leave at once. When the
    // input ran out, give the uplink a moment to deliver them.
    if !stopped && let (Some(_), Some(ob)) = (&uplink, &w.outbox) {
        let deadline = tokio::time::Instant::now() + w.drain;
        while ob.depth() > 0 && tokio::time::Instant::now() < deadline {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
    let uplink_status = match uplink {
        Some(u) => {
            let s = u.status();
            u.stop().await;
            Some(s)
        }
        None => None,
    };
    if let Some(r) = receiver {
        r.stop().await;
    }
    if let Some(t) = twin_check {
        t.abort();
    }
    if let Some(s) = status {
        s.stop().await;
    }
    let contested = twin_rx.borrow().clone();
    AgentReport {
        stats: agent.stats,
        accepted,
        skipped,
        end,
        uplink: uplink_status,
        outbox_depth: w.outbox.as_ref().map(Outbox::depth),
        model_version: agent.model_version().map(str::to_owned),
        latencies: out.latencies,
        logs: out.logs,
        recovered,
        contested,
    }
}
