//! Live input: the JSON bodies a shop's sensors publish on
//! `<prefix>/<store>/sensors/<stream>`, through the same sanitizer as a
//! replay. Only `edge` and `fleet` know Zenoh.

use hri_shared::keys::Keys;
use hri_shared::sensor::{SensorMessage, SensorStats, Topic};
use tokio::sync::mpsc;
use zenoh::handlers::FifoChannelHandler;
use zenoh::pubsub::Subscriber;
use zenoh::sample::Sample;

use super::{Gate, SourceCounters, SourceEnd, SourceError, SourceOptions};

/// A subscription to one store's sensor streams, declared before the
/// source runs so that nothing published after construction is missed.
pub struct LiveSource {
    subscriber: Subscriber<FifoChannelHandler<Sample>>,
    opts: SourceOptions,
    counters: SourceCounters,
}

impl LiveSource {
    /// Subscribes to `<prefix>/<store>/sensors/*` on an open session.
    pub async fn subscribe(
        session: &zenoh::Session,
        keys: &Keys,
        store: &str,
        opts: SourceOptions,
    ) -> Result<Self, SourceError> {
        let key = keys.sensors_all(store)?;
        let subscriber = session
            .declare_subscriber(key)
            .await
            .map_err(SourceError::Zenoh)?;
        Ok(Self {
            subscriber,
            opts,
            counters: SourceCounters::default(),
        })
    }

    /// The counters, readable while it runs.
    pub fn counters(&self) -> SourceCounters {
        self.counters.clone()
    }

    /// Runs until the receiver is dropped or the session closes.
    pub async fn run(
        self,
        tx: mpsc::Sender<SensorMessage>,
    ) -> Result<(SourceEnd, SensorStats), SourceError> {
        let mut gate = Gate::new(&self.opts, self.counters.clone(), "live");
        loop {
            let sample = tokio::select! {
                r = self.subscriber.recv_async() => match r {
                    Ok(s) => s,
                    Err(_) => return Ok((SourceEnd::Disconnected, gate.stats())),
                },
                () = tx.closed() => return Ok((SourceEnd::ReceiverClosed, gate.stats())),
            };
            let key = sample.key_expr().as_str();
            let stream = key.rsplit('/').next().unwrap_or_default();
            let body = sample.payload().to_bytes();
            if let Some(m) = gate.bytes(Topic::from_stream(stream), key, &body)
                && tx.send(m).await.is_err()
            {
                return Ok((SourceEnd::ReceiverClosed, gate.stats()));
            }
        }
    }
}
