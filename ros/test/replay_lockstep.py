#!/usr/bin/python3
"""Replays the sensor topics of a bag into stem_node frame by frame: for each image stamp it
publishes /clock, camera_info, odometry, depth and labels of that stamp (as recorded, via the
rosbag API) and waits for stem_node's status with that stamp, so the replay does not depend on
CPU load. Usage: replay_lockstep.py BAG"""
import struct
import sys
import time

import rosbag
import rospy

SENSORS = ["/clock", "/camera_info", "/odometry", "/depth", "/labels"]


def main():
    bag = rosbag.Bag(sys.argv[1])
    rospy.init_node("replay_lockstep", anonymous=True)
    frames, publishers, pending = {}, {}, []
    for topic, msg, _ in bag.read_messages(topics=SENSORS):
        if topic not in publishers:
            publishers[topic] = rospy.Publisher(topic, type(msg), queue_size=100, latch=(topic == "/camera_info"))
        if topic == "/clock":
            pending.append((topic, msg))  # published with the frame that follows
            continue
        key = msg.header.stamp.to_nsec()
        frames.setdefault(key, []).extend(pending)
        pending = []
        frames[key].append((topic, msg))
    answered = set()

    def on_status(raw):
        # DiagnosticArray starts with its Header: seq (uint32), stamp (uint32 sec, uint32 nsec).
        _, sec, nsec = struct.unpack_from("<III", raw._buff, 0)
        answered.add(sec * 1000000000 + nsec)

    rospy.Subscriber("/status", rospy.AnyMsg, on_status)
    deadline = time.time() + 30
    while time.time() < deadline and not all(p.get_num_connections() > 0 for p in publishers.values()):
        time.sleep(0.05)
    time.sleep(0.5)
    timeouts = 0
    for key in sorted(frames):
        images = [m for t, m in frames[key] if t in ("/depth", "/labels")]
        for topic, msg in frames[key]:
            publishers[topic].publish(msg)
        if len(images) < 2:
            continue  # the camera info before the first frame: answered by "ready"
        limit = time.time() + 10
        while key not in answered and time.time() < limit and not rospy.is_shutdown():
            time.sleep(0.0005)
        timeouts += key not in answered
    print(f"replayed {len(frames)} stamps, {timeouts} without an answer")
    sys.exit(1 if timeouts else 0)


if __name__ == "__main__":
    main()
