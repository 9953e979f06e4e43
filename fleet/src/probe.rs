//! Asking the fleet how its robots are: liveliness tokens and status
//! queryables. A robot that does not answer in time counts as not alive /
//! without status.

use std::collections::BTreeMap;
use std::time::Duration;

use hri_shared::keys::Keys;
use hri_shared::status::RobotStatus;

use crate::rollout::Health;

/// `(store, robot)` of every live token under `keys.all_alive()`.
pub async fn alive(
    session: &zenoh::Session,
    keys: &Keys,
    timeout: Duration,
) -> Vec<(String, String)> {
    let Ok(replies) = session
        .liveliness()
        .get(keys.all_alive())
        .timeout(timeout)
        .await
    else {
        return Vec::new();
    };
    let mut out = Vec::new();
    while let Ok(r) = replies.recv_async().await {
        if let Ok(s) = r.result()
            && let Some((st, ro)) = keys.parse_robot_key(s.key_expr().as_str(), "alive")
        {
            out.push((st.to_owned(), ro.to_owned()));
        }
    }
    out.sort();
    out.dedup();
    out
}

/// Every status that answers on `selector` (one robot's key or all), kept
/// only when it names the robot of the key it came on: the router's access
/// control lets a shop answer only under its own keys, so a status cannot
/// speak for another shop's robot.
pub async fn statuses(
    session: &zenoh::Session,
    selector: &str,
    timeout: Duration,
) -> Vec<RobotStatus> {
    let Ok(replies) = session.get(selector).timeout(timeout).await else {
        return Vec::new();
    };
    let mut out = Vec::new();
    while let Ok(r) = replies.recv_async().await {
        let Ok(s) = r.result() else { continue };
        let Ok(st) = serde_json::from_slice::<RobotStatus>(&s.payload().to_bytes()) else {
            continue;
        };
        let key = s.key_expr().as_str();
        if key.ends_with(&format!("/{}/{}/status", st.store, st.robot)) {
            out.push(st);
        } else {
            tracing::warn!(
                "refused a status on {key}: it speaks for {}/{}",
                st.store,
                st.robot
            );
            crate::metrics::security_refused("status_not_its_robot");
        }
    }
    out
}

/// Health of each canary (`store/robot`), for the rollout check.
pub async fn canaries(
    session: &zenoh::Session,
    keys: &Keys,
    canaries: &[String],
    timeout: Duration,
) -> BTreeMap<String, Health> {
    let live = alive(session, keys, timeout).await;
    let mut out = BTreeMap::new();
    for c in canaries {
        let Some((store, robot)) = c.split_once('/') else {
            continue;
        };
        let Ok(key) = keys.status(store, robot) else {
            continue;
        };
        let status = statuses(session, &key, timeout)
            .await
            .into_iter()
            .find(|s| s.store == store && s.robot == robot);
        let is_alive = live.iter().any(|(s, r)| s == store && r == robot);
        out.insert(
            c.clone(),
            Health {
                alive: is_alive,
                status,
            },
        );
    }
    out
}
