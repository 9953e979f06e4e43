//! Zenoh's access control for a fleet, enforced by the site router that
//! every identity connects to (`configs/secure/router.json5`).
//!
//! Default deny, in both directions: a link whose username matches no
//! subject can neither send nor receive anything. A shop (username = its
//! store id) may do anything under `<prefix>/<store>/**` and, on the
//! fleet's keys, only ask (the rollout, model bundles): it cannot announce
//! a rollout, answer a model fetch, write another shop's records, declare
//! another shop's liveliness or status, or call admin. The learner may do
//! anything under the prefix. An operator may only query
//! `<prefix>/fleet/admin/*`. Zenoh drops what a rule does not allow
//! silently: the sender sees a query with no answer, a put nobody gets.

use serde_json::{Value, json};

/// Every message kind Zenoh's ACL knows (`AclMessage`, zenoh 1.10).
const ALL: &[&str] = &[
    "put",
    "delete",
    "declare_subscriber",
    "query",
    "declare_queryable",
    "reply",
    "liveliness_token",
    "declare_liveliness_subscriber",
    "liveliness_query",
];

/// Who may use a fleet's keys: one username per identity. A shop's
/// username is its store id, so the ACL can bind it to its own keys.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FleetIdentities {
    /// The key prefix (`hri`).
    pub prefix: String,
    /// The learner's username.
    pub learner: String,
    /// Usernames allowed to call the learner's admin verbs.
    pub operators: Vec<String>,
    /// Store ids, each also the username of that shop's agents and bridges.
    pub stores: Vec<String>,
    /// Links are mutual TLS: a subject then also needs the certificate
    /// whose common name is its username (both must match).
    pub tls: bool,
}

impl FleetIdentities {
    /// The demo topology's identities: `learner`, `operator` and the given
    /// stores, under `prefix`.
    pub fn demo(prefix: &str, stores: &[&str]) -> Self {
        Self {
            prefix: prefix.to_owned(),
            learner: "learner".to_owned(),
            operators: vec!["operator".to_owned()],
            stores: stores.iter().map(|s| (*s).to_owned()).collect(),
            tls: false,
        }
    }

    /// The same identities over mutual TLS ([`Self::tls`]).
    pub fn with_tls(mut self, tls: bool) -> Self {
        self.tls = tls;
        self
    }

    /// The `access_control` object of the router's Zenoh config.
    pub fn access_control(&self) -> Value {
        let p = &self.prefix;
        let mut rules = vec![
            rule("learner", "ingress_egress", ALL, &[format!("{p}/**")]),
            rule(
                "operator-in",
                "ingress",
                &["query"],
                &[format!("{p}/fleet/admin/*")],
            ),
            rule(
                "operator-out",
                "egress",
                &["reply", "declare_queryable"],
                &[format!("{p}/fleet/admin/*")],
            ),
        ];
        let tls = self.tls;
        let mut subjects = vec![
            subject("learner", std::slice::from_ref(&self.learner), tls),
            subject("operators", &self.operators, tls),
        ];
        let mut policies = vec![
            policy("learner", &["learner"], &["learner"]),
            policy(
                "operators",
                &["operator-in", "operator-out"],
                &["operators"],
            ),
        ];
        if !self.stores.is_empty() {
            rules.extend(shop_common_rules(p));
            subjects.push(subject("shops", &self.stores, tls));
            policies.push(policy(
                "shops",
                &["shop-in-fleet", "shop-out-fleet", "shop-out-learner"],
                &["shops"],
            ));
        }
        for s in &self.stores {
            let (r, sub, pol) = store_entries(p, s, tls);
            rules.extend(r);
            subjects.push(sub);
            policies.push(pol);
        }
        json!({
            "enabled": true,
            "default_permission": "deny",
            "rules": rules,
            "subjects": subjects,
            "policies": policies,
        })
    }
}

/// The rules every shop shares: ask for the rollout and bundles, and hear
/// the learner's answers, announcements, queries and declarations.
fn shop_common_rules(p: &str) -> Vec<Value> {
    let fleet = [format!("{p}/fleet/rollout"), format!("{p}/fleet/model/*")];
    vec![
        rule(
            "shop-in-fleet",
            "ingress",
            &["query", "declare_subscriber"],
            &fleet,
        ),
        rule(
            "shop-out-fleet",
            "egress",
            &["put", "reply", "declare_queryable", "declare_subscriber"],
            &fleet,
        ),
        rule(
            "shop-out-learner",
            "egress",
            &[
                "query",
                "declare_queryable",
                "declare_subscriber",
                "liveliness_query",
                "declare_liveliness_subscriber",
            ],
            &[
                format!("{p}/*/*/record/**"),
                format!("{p}/*/*/status"),
                format!("{p}/*/*/alive"),
            ],
        ),
    ]
}

/// One shop's own entries: everything under `<p>/<store>/**`, both ways,
/// for the username `store` (and with `tls`, the certificate named
/// `store`). `hri keys new-site` prints these for a new shop.
pub fn store_entries(prefix: &str, store: &str, tls: bool) -> (Vec<Value>, Value, Value) {
    let own = [format!("{prefix}/{store}/**")];
    let id = format!("shop-{store}");
    let rule_id = format!("{id}-own");
    let rules = vec![rule(&rule_id, "ingress_egress", ALL, &own)];
    let sub = subject(&id, &[store.to_owned()], tls);
    let pol = policy(&id, &[&rule_id], &[&id]);
    (rules, sub, pol)
}

fn rule(id: &str, flows: &str, messages: &[&str], keys: &[String]) -> Value {
    let flows: &[&str] = match flows {
        "ingress" => &["ingress"],
        "egress" => &["egress"],
        _ => &["ingress", "egress"],
    };
    json!({
        "id": id,
        "messages": messages,
        "flows": flows,
        "permission": "allow",
        "key_exprs": keys,
    })
}

/// Zenoh matches a subject when every property it lists matches the link,
/// so with `tls` a link needs both the name's password and its certificate.
fn subject(id: &str, usernames: &[String], tls: bool) -> Value {
    match tls {
        true => json!({ "id": id, "usernames": usernames, "cert_common_names": usernames }),
        false => json!({ "id": id, "usernames": usernames }),
    }
}

fn policy(id: &str, rules: &[&str], subjects: &[&str]) -> Value {
    json!({ "id": id, "rules": rules, "subjects": subjects })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zenoh_accepts_the_acl_and_binds_each_shop_to_its_keys() {
        let ids = FleetIdentities::demo("hri", &["store-a", "store-b"]);
        let acl = ids.access_control();
        let mut cfg = zenoh::Config::default();
        cfg.insert_json5("access_control", &acl.to_string())
            .expect("zenoh reads the acl");
        assert_eq!(acl["default_permission"], "deny");
        let own: Vec<_> = acl["rules"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|r| r["id"] == "shop-store-b-own")
            .collect();
        assert_eq!(own[0]["key_exprs"], json!(["hri/store-b/**"]));
        let shops = &acl["subjects"].as_array().unwrap()[2];
        assert_eq!(shops["usernames"], json!(["store-a", "store-b"]));
    }

    #[test]
    fn the_shipped_router_enforces_this_acl_for_the_demo_stores() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../configs/secure/router.json5"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let body: Value = serde_json::from_str(text.split_once('\n').unwrap().1).unwrap();
        let ids = FleetIdentities::demo("hri", &["store-a", "store-b", "store-c"]).with_tls(true);
        assert_eq!(
            body["access_control"],
            ids.access_control(),
            "{path}: regenerate with `hri keys new-fleet`"
        );
    }
}
