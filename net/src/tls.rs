//! A fleet's own certificate authority and the certificates it issues for
//! Zenoh's TLS links (`tls/HOST:PORT` endpoints, mutual authentication):
//! the site router proves its name to every process, and every process
//! proves to the router which identity it is, by the certificate's common
//! name (the subject Zenoh's access control matches, [`crate::acl`]).
//!
//! Keys are ECDSA P-256, made and signed with `ring`, the backend Zenoh's
//! rustls already uses, so TLS adds no second crypto library to a build.

use std::path::{Path, PathBuf};

use rcgen::{
    BasicConstraints, CertificateParams, DistinguishedName, DnType, ExtendedKeyUsagePurpose, IsCa,
    Issuer, KeyPair, KeyUsagePurpose,
};

/// The fleet CA's subject: fixed, so a CA loaded back from its key file
/// signs with the same issuer name its certificate carries.
const CA_NAME: &str = "hri fleet CA";
/// How long a certificate issued here is valid; a new one is issued
/// (`hri keys new-site`) well before.
const VALID_DAYS: i64 = 3650;

/// Making, reading or signing a certificate failed.
#[derive(Debug, thiserror::Error)]
pub enum TlsError {
    /// rcgen refused a name or key.
    #[error("{what}: {source}")]
    Cert {
        /// What was being made or read.
        what: String,
        /// rcgen's reason.
        source: rcgen::Error,
    },
    /// A server name that is neither an IP address nor a DNS host name
    /// (rcgen would write any string into the certificate, and no client
    /// could then connect under it).
    #[error("{host:?} is not an IP address or a DNS host name: {why}")]
    Host {
        /// The name as given.
        host: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The reason.
        source: std::io::Error,
    },
}

fn cert_err(what: impl Into<String>) -> impl FnOnce(rcgen::Error) -> TlsError {
    let what = what.into();
    move |source| TlsError::Cert { what, source }
}

/// A certificate and its private key, both PEM.
#[derive(Clone)]
pub struct Issued {
    /// The certificate (public).
    pub cert_pem: String,
    /// The private key, PKCS#8 (secret).
    pub key_pem: String,
}

impl std::fmt::Debug for Issued {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // A private key never goes to a log by accident.
        write!(
            f,
            "Issued {{ cert_pem: {} bytes, key: <hidden> }}",
            self.cert_pem.len()
        )
    }
}

/// The fleet's certificate authority: every router and identity trusts
/// its certificate, and only certificates it signed open a link.
pub struct FleetCa {
    cert_pem: String,
    key: KeyPair,
}

impl FleetCa {
    /// A new CA with a fresh key.
    pub fn generate() -> Result<Self, TlsError> {
        let key = KeyPair::generate().map_err(cert_err("a CA key"))?;
        let cert = ca_params()
            .self_signed(&key)
            .map_err(cert_err("the CA certificate"))?;
        Ok(Self {
            cert_pem: cert.pem(),
            key,
        })
    }

    /// The CA of `ca.cert.pem` and `ca.key.pem` in `dir` (as [`crate::write_fleet`]
    /// left them), to issue more certificates.
    pub fn load(dir: &Path) -> Result<Self, TlsError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read_to_string(&path).map_err(|source| TlsError::Io { path, source })
        };
        let cert_pem = read(CA_CERT)?;
        let key_path = dir.join(CA_KEY);
        let key = KeyPair::from_pem(&read(CA_KEY)?).map_err(cert_err(format!(
            "{}: a PKCS#8 private key",
            key_path.display()
        )))?;
        Ok(Self { cert_pem, key })
    }

    /// The CA's certificate, PEM: what every process pins as
    /// `root_ca_certificate`.
    pub fn cert_pem(&self) -> &str {
        &self.cert_pem
    }

    /// The CA's private key, PEM (secret: it issues identities).
    pub fn key_pem(&self) -> String {
        self.key.serialize_pem()
    }

    /// A certificate for the identity `name` (its common name, which the
    /// router's access control matches), good for client authentication;
    /// `hosts` (IP addresses or DNS names) make it a server's too, under
    /// those names (a router's: processes check the name they connect to).
    pub fn issue(&self, name: &str, hosts: &[String]) -> Result<Issued, TlsError> {
        let what = format!("the certificate of {name:?}");
        for h in hosts {
            check_server_name(h)?;
        }
        let mut params = CertificateParams::new(hosts.to_vec()).map_err(cert_err(&what))?;
        params.distinguished_name = DistinguishedName::new();
        params.distinguished_name.push(DnType::CommonName, name);
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        params.extended_key_usages = vec![ExtendedKeyUsagePurpose::ClientAuth];
        if !hosts.is_empty() {
            params
                .extended_key_usages
                .push(ExtendedKeyUsagePurpose::ServerAuth);
        }
        params.use_authority_key_identifier_extension = true;
        set_validity(&mut params);
        let key = KeyPair::generate().map_err(cert_err(&what))?;
        let issuer = Issuer::new(ca_params(), &self.key);
        let cert = params.signed_by(&key, &issuer).map_err(cert_err(&what))?;
        Ok(Issued {
            cert_pem: cert.pem(),
            key_pem: key.serialize_pem(),
        })
    }
}

/// A certificate's server name must be an IP address or a DNS host name:
/// letters, digits and `-` in dot-separated labels of 1-63 characters, 253
/// in all. Wildcards are refused too: one router's certificate should not
/// vouch for every host of a domain. Public so a command can refuse a bad
/// name before it writes anything.
pub fn check_server_name(host: &str) -> Result<(), TlsError> {
    let bad = |why| {
        Err(TlsError::Host {
            host: host.to_owned(),
            why,
        })
    };
    if host.parse::<std::net::IpAddr>().is_ok() {
        return Ok(());
    }
    let name = host.strip_suffix('.').unwrap_or(host);
    if name.is_empty() {
        return bad("it is empty");
    }
    if name.len() > 253 {
        return bad("longer than 253 characters");
    }
    if name.contains('*') {
        return bad("wildcards are not issued");
    }
    for label in name.split('.') {
        if label.is_empty() || label.len() > 63 {
            return bad("every dot-separated label has 1 to 63 characters");
        }
        if !label
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-')
        {
            return bad("a label holds only letters, digits and '-'");
        }
        if label.starts_with('-') || label.ends_with('-') {
            return bad("a label neither starts nor ends with '-'");
        }
    }
    if name
        .rsplit('.')
        .next()
        .is_some_and(|tld| tld.bytes().all(|b| b.is_ascii_digit()))
    {
        return bad("an all-digit last label is neither a name nor an IP address");
    }
    Ok(())
}

/// The CA's certificate file in a fleet's folder.
pub const CA_CERT: &str = "ca.cert.pem";
/// The CA's private key file in a fleet's folder.
pub const CA_KEY: &str = "ca.key.pem";

/// The certificate file of identity `name`.
pub fn cert_file(name: &str) -> String {
    format!("{name}.cert.pem")
}

/// The private key file of identity `name`.
pub fn key_file(name: &str) -> String {
    format!("{name}.key.pem")
}

fn ca_params() -> CertificateParams {
    let mut p = CertificateParams::default();
    p.distinguished_name = DistinguishedName::new();
    p.distinguished_name.push(DnType::CommonName, CA_NAME);
    p.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    p.key_usages = vec![KeyUsagePurpose::KeyCertSign, KeyUsagePurpose::CrlSign];
    set_validity(&mut p);
    p
}

fn set_validity(p: &mut CertificateParams) {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() as i64);
    // A day's slack for clocks behind the issuer's.
    let day = 86_400;
    if let (Ok(a), Ok(b)) = (
        time::OffsetDateTime::from_unix_timestamp(now - day),
        time::OffsetDateTime::from_unix_timestamp(now + VALID_DAYS * day),
    ) {
        p.not_before = a;
        p.not_after = b;
    }
}

/// The host of a Zenoh endpoint (`tls/127.0.0.1:7448` -> `127.0.0.1`,
/// `tls/[::1]:7448` -> `::1`), for a router certificate's names.
pub fn endpoint_host(endpoint: &str) -> Option<String> {
    let addr = endpoint.split_once('/')?.1;
    let addr = addr.split(['?', '#']).next()?;
    let host = addr.rsplit_once(':')?.0;
    Some(
        host.trim_start_matches('[')
            .trim_end_matches(']')
            .to_owned(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issued_certificates_name_their_identity_and_the_ca_reloads() {
        let dir = tempfile::tempdir().unwrap();
        let ca = FleetCa::generate().unwrap();
        std::fs::write(dir.path().join(CA_CERT), ca.cert_pem()).unwrap();
        std::fs::write(dir.path().join(CA_KEY), ca.key_pem()).unwrap();
        let again = FleetCa::load(dir.path()).unwrap();
        assert_eq!(again.cert_pem(), ca.cert_pem());
        let c = again.issue("store-x", &[]).unwrap();
        assert!(c.cert_pem.starts_with("-----BEGIN CERTIFICATE-----"));
        assert!(c.key_pem.contains("PRIVATE KEY"));
        assert!(!format!("{c:?}").contains("PRIVATE"));
        assert!(
            ca.issue("router", &["127.0.0.1".into(), "localhost".into()])
                .is_ok()
        );
        std::fs::write(dir.path().join(CA_KEY), "junk").unwrap();
        let e = FleetCa::load(dir.path()).err().unwrap().to_string();
        assert!(e.contains(CA_KEY), "{e}");
        for bad in [
            "",
            "*.example",
            "site_1.example",
            "-site.example",
            "a..b",
            "10.0.0.300",
        ] {
            let e = ca.issue("router", &[bad.into()]).err().unwrap();
            assert!(matches!(e, TlsError::Host { .. }), "{bad:?}: {e}");
        }
        for good in [
            "site-1.shop.internal",
            "localhost",
            "::1",
            "10.0.0.3",
            "router.lan.",
        ] {
            assert!(ca.issue("router", &[good.into()]).is_ok(), "{good:?}");
        }
        assert_eq!(endpoint_host("tls/127.0.0.1:7448").unwrap(), "127.0.0.1");
        assert_eq!(endpoint_host("tls/[::1]:7448").unwrap(), "::1");
        assert_eq!(
            endpoint_host("tls/site.example:7448").unwrap(),
            "site.example"
        );
    }
}
