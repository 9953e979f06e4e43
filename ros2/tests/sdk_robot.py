"""A ROS 2 robot written with zenoh-ros2-sdk (PyPI), not with our code:
it subscribes to the bridge's goal, say and pointing topics, publishes a
people tracker's frames, its own pose and speech-done, and, as a ROS4HRI
(REP-155) perception stack would, a tracked person (`hri_msgs/IdsList`,
its TF frame `person_<id>`, its voice id) and that voice's speech
(`hri_msgs/LiveSpeech`, a partial then a final result); it prints one JSON
line per event for the Rust test (ops/tests/ros2_bridge.rs) to check.

usage: sdk_robot.py ROUTER_PORT MESSAGES_DIR SECONDS
The SDK cannot download message definitions here, so they are written to
MESSAGES_DIR and given to it explicitly.
"""
import json
import math
import os
import sys
import time

DEFINITIONS = {
    "builtin_interfaces/msg/Time": "int32 sec\nuint32 nanosec\n",
    "std_msgs/msg/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "std_msgs/msg/String": "string data\n",
    "geometry_msgs/msg/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/msg/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
    "geometry_msgs/msg/Pose": "Point position\nQuaternion orientation\n",
    "geometry_msgs/msg/PoseStamped": "std_msgs/Header header\nPose pose\n",
    "geometry_msgs/msg/PointStamped": "std_msgs/Header header\nPoint point\n",
    "people_msgs/msg/Person": (
        "string name\ngeometry_msgs/Point position\ngeometry_msgs/Point velocity\n"
        "float64 reliability\nstring[] tagnames\nstring[] tags\n"
    ),
    "people_msgs/msg/People": "std_msgs/Header header\npeople_msgs/Person[] people\n",
    # REP-155 (hri_msgs 2.x for ROS 2) and TF, as their packages define them.
    "geometry_msgs/msg/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/msg/Transform": "Vector3 translation\nQuaternion rotation\n",
    "geometry_msgs/msg/TransformStamped": (
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"
    ),
    "tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
    "hri_msgs/msg/IdsList": "std_msgs/Header header\nstring[] ids\n",
    "hri_msgs/msg/LiveSpeech": (
        "std_msgs/Header header\nstring incremental\nstring final\nfloat64 confidence\n"
        "string locale\nstring language\n"
    ),
}


def say(event, **fields):
    print(json.dumps(dict(event=event, **fields)), flush=True)


def main():
    port, messages_dir, seconds = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
    for name, text in DEFINITIONS.items():
        path = os.path.join(messages_dir, name + ".msg")
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)
    from zenoh_ros2_sdk import ROS2Publisher, ROS2Subscriber, ZenohSession, get_registry

    get_registry(messages_dir)  # before anything asks for a definition
    from rosbags.typesys import get_types_from_msg

    session = ZenohSession.get_instance("127.0.0.1", port)
    # Every definition into the SDK's type store, nested ones included.
    types = {}
    for name, text in DEFINITIONS.items():
        types.update(get_types_from_msg(text, name))
    session.store.register(types)
    kw = dict(router_ip="127.0.0.1", router_port=port, node_name="sdk_robot")

    def sub(topic, ty, on):
        s = ROS2Subscriber(topic=topic, msg_type=ty, callback=on,
                           msg_definition=DEFINITIONS[ty], **kw)
        say("hash", type=ty, hash=s.type_hash, key=s.keyexpr)
        return s

    def on_goal(m):
        q = m.pose.orientation
        say("goal", x=m.pose.position.x, y=m.pose.position.y,
            theta=math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)),
            stamp=m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, frame=m.header.frame_id)

    subs = [
        sub("/hri/goal", "geometry_msgs/msg/PoseStamped", on_goal),
        sub("/hri/say", "std_msgs/msg/String", lambda m: say("say", text=m.data)),
        sub("/hri/point_target", "geometry_msgs/msg/PointStamped",
            lambda m: say("point", x=m.point.x, y=m.point.y)),
    ]

    def pub(topic, ty):
        p = ROS2Publisher(topic=topic, msg_type=ty, msg_definition=DEFINITIONS[ty], **kw)
        say("hash", type=ty, hash=p.type_hash, key=p.keyexpr)
        return p

    tracks = pub("/hri/tracks", "people_msgs/msg/People")
    pose = pub("/hri/robot_pose", "geometry_msgs/msg/PoseStamped")
    done = pub("/hri/speech_done", "std_msgs/msg/String")
    persons = pub("/humans/persons/tracked", "hri_msgs/msg/IdsList")
    tf = pub("/tf", "tf2_msgs/msg/TFMessage")
    voice_id = pub("/humans/persons/p-3/voice_id", "std_msgs/msg/String")
    speech = pub("/humans/voices/v-3/speech", "hri_msgs/msg/LiveSpeech")
    T = session.store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    Point, Person = T["geometry_msgs/msg/Point"], T["people_msgs/msg/Person"]
    Pose, Quaternion = T["geometry_msgs/msg/Pose"], T["geometry_msgs/msg/Quaternion"]
    Vector3, Transform = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Transform"]
    TransformStamped = T["geometry_msgs/msg/TransformStamped"]
    say("ready")
    end = time.time() + seconds
    k = 0
    while time.time() < end:
        k += 1
        stamp = Time(sec=100 + k, nanosec=250_000_000)
        header = Header(stamp=stamp, frame_id="map")
        tracks.publish(header=header, people=[
            Person(name="c-7", position=Point(x=1.5, y=2.5, z=0.0),
                   velocity=Point(x=0.0, y=0.0, z=0.0), reliability=0.9,
                   tagnames=["role", "theta"], tags=["customer", "0.5"]),
        ])
        pose.publish(header=header, pose=Pose(position=Point(x=0.75, y=-1.0, z=0.0),
                                              orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)))
        done.publish(data="done")
        # The person at (2, 1) facing 1 rad, in the map frame.
        tf.publish(transforms=[TransformStamped(
            header=header, child_frame_id="person_p-3",
            transform=Transform(translation=Vector3(x=2.0, y=1.0, z=0.0),
                                rotation=Quaternion(x=0.0, y=0.0, z=math.sin(0.5),
                                                    w=math.cos(0.5))))])
        persons.publish(header=header, ids=["p-3"])
        voice_id.publish(data="v-3")
        said = Header(stamp=Time(sec=200 + k, nanosec=0), frame_id="")
        speech.publish(header=said, incremental="how much", final="", confidence=0.0,
                       locale="en_GB", language="")
        said = Header(stamp=Time(sec=200 + k, nanosec=500_000_000), frame_id="")
        speech.publish(header=said, incremental="", final="how much is this camera",
                       confidence=0.8, locale="en_GB", language="")
        time.sleep(0.2)
    for s in subs:
        s.close()
    for p in (tracks, pose, done, persons, tf, voice_id, speech):
        p.close()
    say("end")


if __name__ == "__main__":
    main()
