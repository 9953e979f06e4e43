use hri_shared::command::{CommandBody, RobotCommand};
use hri_shared::feedback::FeedbackEvent;
use hri_shared::sensor::Role;

use crate::cdr;
use crate::graph::{Direction, Node, topic_key};
use crate::msgs::*;
use crate::translate::{Outgoing, command_to_ros, people_to_tracks, pose_to_feedback};

// Hashes ROS 2 (Jazzy) itself announces for these types, as seen in
// rmw_zenoh keys: a wrong description or JSON layout changes them.
const STRING_HASH: &str = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18";
const POSE_STAMPED_PREFIX: &str = "RIHS01_10f3786d7d40fd2b";
// The rest as zenoh-ros2-sdk computes it from the .msg files.
const POSE_STAMPED_HASH: &str =
    "RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8";

#[test]
fn type_hashes_match_the_ones_ros2_announces() {
    assert_eq!(StringMsg::type_hash().unwrap(), STRING_HASH);
    let h = PoseStamped::type_hash().unwrap();
    assert!(h.starts_with(POSE_STAMPED_PREFIX), "{h}");
    assert_eq!(h, POSE_STAMPED_HASH);
    assert_eq!(h.len(), "RIHS01_".len() + 64);
    assert_ne!(PointStamped::type_hash().unwrap(), h);
}

#[test]
fn keys_and_tokens_follow_rmw_zenoh() {
    let ty = StringMsg::TYPE;
    assert_eq!(
        topic_key(0, "/chatter", &ty, STRING_HASH),
        format!("0/chatter/std_msgs::msg::dds_::String_/{STRING_HASH}")
    );
    let node = Node {
        domain: 3,
        zid: "6eeb7dddf6026d46".into(),
        id: 0,
        namespace: "/".into(),
        name: "talker".into(),
    };
    assert_eq!(
        node.token(),
        "@ros2_lv/3/6eeb7dddf6026d46/0/0/NN/%/%/talker"
    );
    assert_eq!(
        node.endpoint_token(11, Direction::Publisher, "/hri/say", &ty, STRING_HASH),
        format!(
            "@ros2_lv/3/6eeb7dddf6026d46/0/11/MP/%/%/talker/%hri%say/std_msgs::msg::dds_::String_/{STRING_HASH}/::,10:,:,:,,"
        )
    );
}

#[test]
fn cdr_has_the_encapsulation_header_and_ros_layout() {
    let bytes = cdr::encode(&StringMsg { data: "hi".into() });
    // header, u32 length 3 (with the NUL), "hi\0"
    assert_eq!(bytes, [0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0]);
    assert_eq!(cdr::decode::<StringMsg>(&bytes).unwrap().data, "hi");
    assert!(cdr::decode::<StringMsg>(&[0, 1]).is_err());
    assert!(cdr::decode::<StringMsg>(&[0, 7, 0, 0, 0, 0, 0, 0]).is_err());
    let p = PoseStamped {
        header: Header {
            stamp: Time::from_secs(12.25),
            frame_id: "map".into(),
        },
        pose: Pose {
            position: Point {
                x: 1.5,
                y: -2.0,
                z: 0.0,
            },
            orientation: Quaternion::yaw(1.0),
        },
    };
    let bytes = cdr::encode(&p);
    // stamp (8) + frame_id (4 + 4) = 16, doubles aligned to 8: 16 + 7 * 8
    assert_eq!(bytes.len(), 4 + 16 + 7 * 8);
    assert_eq!(cdr::decode::<PoseStamped>(&bytes).unwrap(), p);
}

#[test]
fn commands_become_standard_messages() {
    let go = RobotCommand::new(
        1,
        7.5,
        Some("s"),
        CommandBody::GoTo {
            x: 1.0,
            y: 2.0,
            theta: 0.5,
            replan: false,
        },
    );
    let out = command_to_ros(&go);
    let [Outgoing::Goal(g)] = out.as_slice() else {
        panic!("go_to is one goal: {out:?}")
    };
    assert_eq!((g.pose.position.x, g.pose.position.y), (1.0, 2.0));
    assert!((g.pose.orientation.heading() - 0.5).abs() < 1e-12);
    assert_eq!(
        (g.header.stamp.sec, g.header.stamp.nanosec),
        (7, 500_000_000)
    );
    assert_eq!(g.header.frame_id, "map");
    let point = RobotCommand::new(
        2,
        8.0,
        None,
        CommandBody::Point {
            pointing: hri_shared::deictic::Pointing::Casual,
            descriptive: true,
            x: 0.9,
            y: 3.0,
            utterance: "Over there.".into(),
        },
    );
    let out = command_to_ros(&point);
    assert!(matches!(&out[0], Outgoing::PointAt(p) if p.point.x == 0.9 && p.point.y == 3.0));
    assert!(matches!(&out[1], Outgoing::Say(s) if s.data == "Over there."));
}

#[test]
fn people_become_tracks_with_roles_and_headings() {
    let person = |name: &str, tags: &[(&str, &str)], vx: f64| Person {
        name: name.into(),
        position: Point {
            x: 1.0,
            y: 2.0,
            z: 0.0,
        },
        velocity: Point {
            x: vx,
            y: vx,
            z: 0.0,
        },
        reliability: 0.9,
        tagnames: tags.iter().map(|t| t.0.into()).collect(),
        tags: tags.iter().map(|t| t.1.into()).collect(),
    };
    let msg = People {
        header: Header {
            stamp: Time::from_secs(3.0),
            frame_id: "map".into(),
        },
        people: vec![
            person("c1", &[], 0.5),
            person("r", &[("role", "robot"), ("theta", "1.25")], 0.0),
            person("c2", &[], 0.0),
        ],
    };
    let f = people_to_tracks(&msg).unwrap();
    assert_eq!(f.t, 3.0);
    assert_eq!(f.people[0].role, Role::Customer);
    assert!((f.people[0].theta - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    assert_eq!((f.people[1].role, f.people[1].theta), (Role::Robot, 1.25));
    assert_eq!(f.people[2].theta, 0.0);
    let bad = People {
        people: vec![person("x", &[("role", "cat")], 0.0)],
        ..msg
    };
    let e = people_to_tracks(&bad).unwrap_err();
    assert!(e.contains("\"x\"") && e.contains("cat"), "{e}");
}

#[test]
fn a_robot_pose_becomes_pose_feedback() {
    let p = PoseStamped {
        header: Header {
            stamp: Time::from_secs(4.0),
            frame_id: "map".into(),
        },
        pose: Pose {
            position: Point {
                x: 2.0,
                y: 1.0,
                z: 0.0,
            },
            orientation: Quaternion::yaw(-2.0),
        },
    };
    let FeedbackEvent::Pose { x, y, theta } = pose_to_feedback(&p).event else {
        panic!("a pose")
    };
    assert_eq!((x, y), (2.0, 1.0));
    assert!((theta + 2.0).abs() < 1e-12);
}
