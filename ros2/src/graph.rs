//! Names on the ROS 2 graph as rmw_zenoh_cpp writes them, so `ros2 topic
//! list`, `ros2 node list` and other rmw_zenoh nodes see the bridge:
//!
//! ```text
//! data:  <domain>/<topic without leading slash>/<dds type>/<type hash>
//! node:  @ros2_lv/<domain>/<zid>/<nid>/<nid>/NN/<enclave>/<ns>/<node>
//! topic: @ros2_lv/<domain>/<zid>/<nid>/<eid>/MP|MS/<enclave>/<ns>/<node>/<topic>/<dds type>/<hash>/<qos>
//! ```
//!
//! In liveliness tokens every `/` inside a name is written `%` (an empty
//! namespace `/` becomes `%`), so each name stays one chunk.

use crate::type_hash::TypeDescription;

/// The liveliness admin space of rmw_zenoh.
pub const ADMIN_SPACE: &str = "@ros2_lv";

/// QoS of every endpoint of the bridge in rmw_zenoh's token form
/// (`reliability:durability:history,depth:deadline:lifespan:liveliness`,
/// empty = the default): reliable, volatile, keep last 10.
pub const QOS: &str = "::,10:,:,:,,";

/// `/` to `%`, as rmw_zenoh mangles names inside a token.
pub fn mangle(name: &str) -> String {
    name.replace('/', "%")
}

/// A node of the bridge on one domain and Zenoh session.
#[derive(Debug, Clone)]
pub struct Node {
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    /// The Zenoh session id (hex) the node's entities live on.
    pub zid: String,
    /// Node id, unique within the session.
    pub id: u32,
    /// Namespace, `/` for none.
    pub namespace: String,
    /// Node name.
    pub name: String,
}

/// Whether an endpoint publishes or subscribes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// `MP`.
    Publisher,
    /// `MS`.
    Subscription,
}

impl Node {
    /// The node's own liveliness token.
    pub fn token(&self) -> String {
        format!(
            "{ADMIN_SPACE}/{}/{}/{}/{}/NN/%/{}/{}",
            self.domain,
            self.zid,
            self.id,
            self.id,
            mangle(&self.namespace),
            mangle(&self.name)
        )
    }

    /// The liveliness token of endpoint `eid` on `topic` (absolute name).
    pub fn endpoint_token(
        &self,
        eid: u32,
        dir: Direction,
        topic: &str,
        ty: &TypeDescription,
        hash: &str,
    ) -> String {
        let kind = match dir {
            Direction::Publisher => "MP",
            Direction::Subscription => "MS",
        };
        format!(
            "{ADMIN_SPACE}/{}/{}/{}/{eid}/{kind}/%/{}/{}/{}/{}/{hash}/{QOS}",
            self.domain,
            self.zid,
            self.id,
            mangle(&self.namespace),
            mangle(&self.name),
            mangle(topic),
            ty.dds_name(),
        )
    }
}

/// The data key of `topic` (absolute, e.g. `/hri/goal`) on `domain`.
pub fn topic_key(domain: u32, topic: &str, ty: &TypeDescription, hash: &str) -> String {
    format!(
        "{domain}/{}/{}/{hash}",
        topic.trim_matches('/'),
        ty.dds_name()
    )
}

/// The attachment rmw_zenoh sends with every sample: sequence number
/// (i64), source timestamp (ns, i64), then the 16-byte publisher gid
/// with its length before it, all little endian.
pub fn attachment(seq: i64, timestamp_ns: i64, gid: &[u8; 16]) -> Vec<u8> {
    let mut a = Vec::with_capacity(33);
    a.extend_from_slice(&seq.to_le_bytes());
    a.extend_from_slice(&timestamp_ns.to_le_bytes());
    a.push(16);
    a.extend_from_slice(gid);
    a
}

/// A publisher gid: the first 16 bytes of SHA-256 of its liveliness token,
/// so it is stable for a token and distinct between endpoints.
pub fn gid_of(token: &str) -> [u8; 16] {
    use sha2::{Digest, Sha256};
    let d = Sha256::digest(token.as_bytes());
    let mut g = [0u8; 16];
    g.copy_from_slice(&d[..16]);
    g
}
