//! The shipped Zenoh JSON5 files and the rendered configuration are
//! accepted by Zenoh itself, with scouting off.

use std::path::{Path, PathBuf};

use hri_shared::config::{ZenohEndpoints, ZenohMode, render_zenoh_json5};

fn configs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/zenoh")
}

fn scouting_off(cfg: &zenoh::Config) {
    assert_eq!(cfg.get_json("scouting/multicast/enabled").unwrap(), "false");
    assert_eq!(cfg.get_json("scouting/gossip/enabled").unwrap(), "false");
}

#[test]
fn shipped_json5_files_parse() {
    for (name, mode) in [("router", "router"), ("edge", "peer"), ("learner", "peer")] {
        let text = std::fs::read_to_string(configs().join(format!("{name}.json5"))).unwrap();
        let cfg = zenoh::Config::from_json5(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            cfg.get_json("mode").unwrap(),
            format!("\"{mode}\""),
            "{name}"
        );
        scouting_off(&cfg);
    }
}

#[test]
fn rendered_configs_parse_in_every_mode() {
    let e = ZenohEndpoints::new(
        &["tcp/127.0.0.1:7447".into()],
        &["tcp/127.0.0.1:7448".into()],
    );
    for mode in [ZenohMode::Peer, ZenohMode::Client, ZenohMode::Router] {
        let cfg = zenoh::Config::from_json5(&render_zenoh_json5(&e, mode)).unwrap();
        scouting_off(&cfg);
        assert!(
            cfg.get_json("connect/endpoints")
                .unwrap()
                .contains("127.0.0.1:7447")
        );
    }
}

#[test]
fn a_base_file_keeps_its_endpoints_unless_the_toml_names_some() {
    let mut e = ZenohEndpoints {
        connect: vec![],
        listen: vec![],
        config: Some(configs().join("learner.json5")),
        mode: None,
    };
    let cfg = hri_net::zenoh_config(&e, ZenohMode::Peer).unwrap();
    assert!(
        cfg.get_json("listen/endpoints")
            .unwrap()
            .contains("127.0.0.1:7447")
    );
    e.listen = vec!["tcp/127.0.0.1:9999".into()];
    let cfg = hri_net::zenoh_config(&e, ZenohMode::Peer).unwrap();
    let listen = cfg.get_json("listen/endpoints").unwrap();
    assert!(
        listen.contains("9999") && !listen.contains("7447"),
        "{listen}"
    );
    scouting_off(&cfg);
    e.config = Some(configs().join("missing.json5"));
    let err = hri_net::zenoh_config(&e, ZenohMode::Peer).unwrap_err();
    assert!(err.to_string().contains("missing.json5"), "{err}");
}

#[test]
fn the_shipped_secure_identities_load_with_their_credentials() {
    let dir = configs().join("../secure");
    for name in ["learner", "operator", "store-a", "store-b", "store-c"] {
        let e = ZenohEndpoints {
            config: Some(dir.join(format!("{name}.json5"))),
            ..Default::default()
        };
        let cfg = hri_net::zenoh_config(&e, ZenohMode::Peer).unwrap();
        assert_eq!(
            cfg.get_json("transport/auth/usrpwd/user").unwrap(),
            format!("\"{name}\"")
        );
        assert!(cfg.get_json("connect/endpoints").unwrap().contains("7448"));
        scouting_off(&cfg);
    }
    let router = ZenohEndpoints {
        config: Some(dir.join("router.json5")),
        ..Default::default()
    };
    let cfg = hri_net::zenoh_config(&router, ZenohMode::Router).unwrap();
    let dict = cfg
        .get_json("transport/auth/usrpwd/dictionary_file")
        .unwrap();
    let dict: String = serde_json::from_str(&dict).unwrap();
    assert!(
        Path::new(&dict).is_file(),
        "read relative to router.json5: {dict}"
    );
    assert_eq!(cfg.get_json("access_control/enabled").unwrap(), "true");
    let fleet = hri_shared::config::FleetConfig::load(&dir.join("fleet.toml")).unwrap();
    assert!(fleet.zenoh.config.unwrap().is_file());
}
