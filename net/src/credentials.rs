//! User/password identities (Zenoh's `auth_usrpwd`): the site router holds
//! a dictionary of `user:password` lines and refuses a link whose peer
//! does not prove one of them (an HMAC over the router's nonce, so the
//! password itself never crosses the link); the username is then the
//! subject its access control ([`crate::acl`]) matches.

use serde_json::{Value, json};

use crate::acl::FleetIdentities;
use hri_shared::config::{ZenohEndpoints, ZenohMode};

/// One identity's username and password.
#[derive(Clone, PartialEq, Eq)]
pub struct Credentials {
    /// The username: a store id for a shop, `learner`, `operator`.
    pub user: String,
    /// The shared secret; 128 random bits in hex when generated here.
    pub password: String,
}

impl std::fmt::Debug for Credentials {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // A password never goes to a log by accident.
        write!(
            f,
            "Credentials {{ user: {:?}, password: <hidden> }}",
            self.user
        )
    }
}

impl Credentials {
    /// Fresh credentials for `user`, the password from the OS's generator.
    pub fn generate(user: &str) -> Result<Self, getrandom::Error> {
        let mut bytes = [0u8; 16];
        getrandom::fill(&mut bytes)?;
        Ok(Self {
            user: user.to_owned(),
            password: bytes.iter().map(|b| format!("{b:02x}")).collect(),
        })
    }

    /// This identity's line in the router's dictionary file.
    pub fn dictionary_line(&self) -> String {
        format!("{}:{}", self.user, self.password)
    }

    /// A whole Zenoh JSON5 config for this identity: `hri`'s usual
    /// settings (scouting off, explicit endpoints, retries) and the
    /// credentials it shows the router.
    /// With `tls`, the identity also shows its certificate (mutual TLS)
    /// and checks the router's against the fleet CA.
    pub fn client_json5(
        &self,
        mode: ZenohMode,
        connect: &[String],
        tls: Option<&TlsFiles>,
    ) -> String {
        let mut root = settings_object(&ZenohEndpoints::connecting(connect), mode);
        root["transport"] = json!({ "auth": { "usrpwd": {
            "user": self.user, "password": self.password,
        }}});
        if let Some(t) = tls {
            root["transport"]["link"] = json!({ "tls": {
                "root_ca_certificate": t.root_ca,
                "enable_mtls": true,
                "connect_certificate": t.cert,
                "connect_private_key": t.key,
            }});
        }
        format!(
            "// Identity {:?} of an hri fleet: keep this file private.\n{root:#}\n",
            self.user
        )
    }
}

/// A site router's Zenoh JSON5 config: it listens on `listen`, admits only
/// the users of `dictionary_file` (a path relative to the config file's
/// folder is resolved against it by [`crate::zenoh_config`]) and enforces
/// the fleet's access control. With `tls`, it accepts only links whose
/// certificate the fleet CA signed, and shows its own (the same one when
/// it connects to another router).
pub fn router_json5(
    listen: &[String],
    dictionary_file: &str,
    ids: &FleetIdentities,
    tls: Option<&TlsFiles>,
) -> String {
    let mut root = settings_object(&ZenohEndpoints::listening(listen), ZenohMode::Router);
    root["transport"] = json!({ "auth": { "usrpwd": { "dictionary_file": dictionary_file }}});
    if let Some(t) = tls {
        root["transport"]["link"] = json!({ "tls": {
            "root_ca_certificate": t.root_ca,
            "enable_mtls": true,
            "listen_certificate": t.cert,
            "listen_private_key": t.key,
            "connect_certificate": t.cert,
            "connect_private_key": t.key,
        }});
    }
    root["access_control"] = ids.access_control();
    format!("// The site router of an hri fleet: authentication and access control.\n{root:#}\n")
}

/// An identity's TLS files as its JSON5 config names them: paths relative
/// to that file's folder (`hri` resolves them, [`crate::zenoh_config`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsFiles {
    /// The fleet CA's certificate, which the peer's must chain to.
    pub root_ca: String,
    /// This identity's certificate.
    pub cert: String,
    /// This identity's private key.
    pub key: String,
}

impl TlsFiles {
    /// The files of identity `name` in a fleet's folder
    /// ([`crate::tls::cert_file`], [`crate::tls::key_file`]).
    pub fn of(name: &str) -> Self {
        Self {
            root_ca: crate::tls::CA_CERT.to_owned(),
            cert: crate::tls::cert_file(name),
            key: crate::tls::key_file(name),
        }
    }
}

fn settings_object(endpoints: &ZenohEndpoints, mode: ZenohMode) -> Value {
    let text = hri_shared::config::render_zenoh_json5(endpoints, mode);
    let body = text.split_once('\n').map_or(text.as_str(), |(_, b)| b);
    // The renderer writes plain JSON after one comment line.
    serde_json::from_str(body)
        .unwrap_or_else(|e| panic!("hri bug: render_zenoh_json5 wrote invalid JSON: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_configs_are_zenoh_configs_with_the_credentials() {
        let c = Credentials::generate("store-x").unwrap();
        assert_eq!(c.password.len(), 32);
        assert_ne!(
            c.password,
            Credentials::generate("store-x").unwrap().password
        );
        assert!(!format!("{c:?}").contains(&c.password));
        let text = c.client_json5(ZenohMode::Peer, &["tcp/127.0.0.1:7448".into()], None);
        let cfg = zenoh::Config::from_json5(&text).unwrap();
        assert_eq!(
            cfg.get_json("transport/auth/usrpwd/user").unwrap(),
            "\"store-x\""
        );
        let ids = FleetIdentities::demo("hri", &["store-x"]);
        let r = router_json5(&["tcp/127.0.0.1:7448".into()], "users.txt", &ids, None);
        let cfg = zenoh::Config::from_json5(&r).unwrap();
        assert_eq!(cfg.get_json("access_control/enabled").unwrap(), "true");
        let tls = TlsFiles::of("store-x");
        let text = c.client_json5(ZenohMode::Peer, &["tls/127.0.0.1:7448".into()], Some(&tls));
        let cfg = zenoh::Config::from_json5(&text).unwrap();
        assert_eq!(
            cfg.get_json("transport/link/tls/connect_certificate")
                .unwrap(),
            "\"store-x.cert.pem\""
        );
        assert_eq!(
            cfg.get_json("transport/link/tls/enable_mtls").unwrap(),
            "true"
        );
        let r = router_json5(
            &["tls/127.0.0.1:7448".into()],
            "users.txt",
            &ids,
            Some(&TlsFiles::of("router")),
        );
        let cfg = zenoh::Config::from_json5(&r).unwrap();
        assert_eq!(
            cfg.get_json("transport/link/tls/listen_private_key")
                .unwrap(),
            "\"router.key.pem\""
        );
        assert_eq!(c.dictionary_line(), format!("store-x:{}", c.password));
    }
}
