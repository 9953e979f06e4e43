//! The live Foxglove view of `hri edge --foxglove-ws ADDR`: the visit
//! log's channels ([`super::channels`]) served over the Foxglove WebSocket
//! protocol by the official SDK, message for message as they are written
//! to the visit's MCAP.
//!
//! A viewer must never slow a decision: the agent's thread only offers
//! each message to a bounded queue ([`QUEUE`] messages) and counts what
//! does not fit as dropped; a thread of its own hands the queue to the
//! SDK, which keeps a bounded backlog per client (dropping the oldest).
//! With no viewer subscribed to a channel, its messages are not even
//! copied.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};

use foxglove::{Context, PartialMetadata, RawChannel, Schema};

use super::channels::{self, Ch};
use hri_shared::sensor::{MESSAGE_ENCODING, SCHEMA_ENCODING};

/// Messages waiting between the agent and the server, at most.
pub const QUEUE: usize = 4096;

/// Starting the server failed.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// The WebSocket server could not start (the port in use, say).
    #[error("Foxglove live view on {addr}: {message}")]
    Start {
        /// The address it was to listen on.
        addr: SocketAddr,
        /// The server's reason.
        message: String,
    },
}

/// What the view has passed on and dropped, over the agent's life.
#[derive(Debug, Default)]
pub struct LiveCounters {
    /// Messages passed to the server.
    pub sent: AtomicU64,
    /// Offered while the queue was full: the viewer fell behind.
    pub dropped: AtomicU64,
}

struct Frame {
    ch: Ch,
    log_time: u64,
    data: Vec<u8>,
}

/// The agent's end: cheap to clone, never blocks.
#[derive(Clone)]
pub struct LiveFeed {
    tx: SyncSender<Frame>,
    channels: Arc<Vec<Arc<RawChannel>>>,
    counters: Arc<LiveCounters>,
}

impl std::fmt::Debug for LiveFeed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveFeed")
            .field("sent", &self.counters.sent)
            .field("dropped", &self.counters.dropped)
            .finish()
    }
}

impl LiveFeed {
    /// Offers one message of channel `ch` (log time in nanoseconds).
    pub fn offer(&self, ch: Ch, log_time: u64, data: &[u8]) {
        if !self.channels[ch as usize].has_sinks() {
            return;
        }
        let frame = Frame {
            ch,
            log_time,
            data: data.to_vec(),
        };
        match self.tx.try_send(frame) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) => {
                self.counters.dropped.fetch_add(1, Ordering::Relaxed);
                metrics::counter!(crate::metrics::LIVE_DROPPED).increment(1);
            }
            // The server stopped: nothing to count.
            Err(TrySendError::Disconnected(_)) => {}
        }
    }

    /// What it has passed on and dropped so far (the status and metrics read these).
    pub fn counters(&self) -> &LiveCounters {
        &self.counters
    }
}

/// A running live view: the server and the thread that feeds it.
pub struct LiveView {
    /// Held for the view's life: the SDK's channels keep only a weak
    /// reference to their context, and a dropped context clears them, so
    /// the server would advertise nothing and drop every message.
    _ctx: std::sync::Arc<Context>,
    server: Option<foxglove::WebSocketServerHandle>,
    feed: LiveFeed,
    addr: SocketAddr,
}

impl LiveView {
    /// Serves the visit log's channels on `addr` (port 0: any free one),
    /// inside the current Tokio runtime; `name` is the server name a
    /// Foxglove user sees (e.g. `hri edge store-a/robot-1`).
    pub async fn start(addr: SocketAddr, name: &str) -> Result<LiveView, LiveError> {
        let err = |message: String| LiveError::Start { addr, message };
        let ctx = Context::new();
        let mut raw = Vec::with_capacity(channels::COUNT);
        for spec in channels::all() {
            let schema = serde_json::to_vec(&spec.schema).map_err(|e| err(e.to_string()))?;
            let ch = ctx
                .channel_builder(spec.topic)
                .message_encoding(MESSAGE_ENCODING)
                .schema(Schema::new(spec.schema_name, SCHEMA_ENCODING, schema))
                .build_raw()
                .map_err(|e| err(e.to_string()))?;
            raw.push(ch);
        }
        let server = ctx
            .websocket_server()
            .name(name)
            .bind(addr.ip().to_string(), addr.port())
            .start()
            .await
            .map_err(|e| err(e.to_string()))?;
        let bound = SocketAddr::new(addr.ip(), server.port());
        let (tx, rx) = sync_channel(QUEUE);
        let counters = Arc::new(LiveCounters::default());
        let channels = Arc::new(raw);
        let out = Arc::clone(&channels);
        let sent = Arc::clone(&counters);
        std::thread::Builder::new()
            .name("foxglove-live".into())
            .spawn(move || forward(rx, &out, &sent))
            .map_err(|e| err(e.to_string()))?;
        Ok(LiveView {
            _ctx: ctx,
            server: Some(server),
            feed: LiveFeed {
                tx,
                channels,
                counters,
            },
            addr: bound,
        })
    }

    /// The address the server listens on (the real port when 0 was asked).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The agent's end of the view.
    pub fn feed(&self) -> LiveFeed {
        self.feed.clone()
    }

    /// Closes every client connection and the listener.
    pub async fn stop(mut self) {
        if let Some(s) = self.server.take() {
            s.stop().wait().await;
        }
    }
}

/// Until every feed is dropped: each queued message to the SDK at its
/// own log time, so the viewer's timeline is the sensor clock.
fn forward(rx: Receiver<Frame>, channels: &[Arc<RawChannel>], counters: &LiveCounters) {
    for f in rx {
        channels[f.ch as usize].log_with_meta(
            &f.data,
            PartialMetadata {
                log_time: Some(f.log_time),
            },
        );
        counters.sent.fetch_add(1, Ordering::Relaxed);
    }
}
