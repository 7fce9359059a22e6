#!/usr/bin/python3
"""Writes a dVRK-like stereo calibration session to a bag, with the glitches a live rig produces, and its truth.

Written on its own (numpy and rosbag only, none of the package's simulator or pose code), so that a test on it does
not share the package's assumptions:
- TF ECM_base -> ECM at 400 Hz from an RCM arm's joints (yaw, pitch, insertion, roll) with encoder jitter, pausing at
  each pose (settling after each cosine move) and moving in joint space between them;
- the target's pose in the left and right camera (PoseStamped, 20 Hz, captured together, the right one stamped 2 ms
  later), recorded 30 ms after their stamps with a few ms of jitter, each topic on its own;
- 1 % of the messages of each camera with a NaN, 1 % of the left ones with the left z 0.5 m off (the right one of the
  pair fine: left and right disagree through the extrinsic), and a wild left pose as the first still observation of
  some pauses (what a detector gives when the board comes to rest half-seen);
- the stereo extrinsic camera_left -> camera_right in a latched /tf_static at the bag's start.
The truth file holds the hand-eye transform (ECM -> camera_left), the extrinsic, the robot's rest pose at each pause
and the stamps of the glitched messages.

    dvrk_like_bag.py --out session.bag --truth truth.yaml [--seed 7] [--poses 12]
"""
import argparse
import math

import numpy as np
import yaml

FRAMES = {'base': 'ECM_base', 'effector': 'ECM', 'left': 'camera_left', 'right': 'camera_right', 'target': 'target'}
TOPICS = {'left': '/left/target_pose', 'right': '/right/target_pose'}


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def transform(R, t):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def inverse(T):
    R, t = T[:3, :3], T[:3, 3]
    return transform(R.T, -R.T.dot(t))


def rotvec(w):
    """Rotation matrix of a rotation vector (Rodrigues)."""
    a = np.linalg.norm(w)
    if a < 1e-15:
        return np.eye(3)
    k = w / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K.dot(K)


def quaternion_xyzw(R):
    """Unit quaternion [qx, qy, qz, qw] of a rotation matrix (Shepperd's method), qw >= 0."""
    tr = np.trace(R)
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
        q[3] = (R[k, j] - R[j, k]) / s
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def pose_yaml(T):
    return {'translation': [float(v) for v in T[:3, 3]], 'rotation': [float(v) for v in quaternion_xyzw(T[:3, :3])]}


def rcm_pose(joints):
    """ECM_base -> ECM of an RCM arm at joints [yaw, pitch (rad), insertion (m), roll (rad)]: the tool points along
    its z through the remote centre at the base's origin."""
    yaw, pitch, insertion, roll = joints
    R = rot_y(yaw).dot(rot_x(pitch))
    return transform(R.dot(rot_z(roll)), R.dot([0.0, 0.0, insertion]))


class Session(object):
    def __init__(self, seed=7, poses=12, pause_s=3.0, move_s=1.5, start_s=1000.0, tf_rate_hz=400.0,
                 camera_rate_hz=20.0, latency_s=0.030, jitter_deg=0.004):
        self.rng = np.random.default_rng(seed)
        self.pause_s, self.move_s, self.start_s = pause_s, move_s, start_s
        self.tf_rate_hz, self.camera_rate_hz, self.latency_s = tf_rate_hz, camera_rate_hz, latency_s
        self.jitter_deg = jitter_deg
        rng = self.rng
        # The truth: camera on the endoscope's tip, looking along it (a 30-degree scope tilt and a few mm off axis),
        # the right camera 5.2 mm beside the left one, the target 0.2 m beyond the remote centre.
        self.effector_T_left = transform(rot_x(math.radians(-30.0)).dot(rotvec(rng.normal(0, 0.05, 3))),
                                         rng.normal(0, 0.003, 3) + [0.0, 0.0, 0.01])
        self.left_T_right = transform(rotvec(np.radians([0.2, -0.3, 0.1])), [0.0052, 0.0001, -0.0002])
        self.base_T_target = transform(rot_x(math.pi).dot(rotvec(rng.normal(0, 0.2, 3))), [0.01, -0.02, 0.2])
        self.joints = self._poses(poses)
        self.noise_deg, self.noise_mm = 0.03, np.array([0.05, 0.05, 0.2])

    def _poses(self, n):
        """n joint vectors, each rotated at least 8 deg from every other one."""
        out = []
        while len(out) < n:
            j = np.array([math.radians(self.rng.uniform(-25, 25)), math.radians(self.rng.uniform(-20, 20)),
                          self.rng.uniform(0.06, 0.12), math.radians(self.rng.uniform(-40, 40))])
            T = rcm_pose(j)
            if all(self._angle(T, rcm_pose(o)) > math.radians(8.0) for o in out):
                out.append(j)
        return out

    @staticmethod
    def _angle(a, b):
        R = a[:3, :3].T.dot(b[:3, :3])
        return math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0)))

    def pause_start(self, k):
        return self.start_s + k * (self.pause_s + self.move_s)

    def end(self):
        return self.pause_start(len(self.joints) - 1) + self.pause_s

    def joints_at(self, t):
        """Noise-free joints at t: still in a pause (after a decaying settling wobble), a cosine move between."""
        period = self.pause_s + self.move_s
        k = int(math.floor((t - self.start_s) / period))
        if k < 0:
            return self.joints[0].copy()
        if k >= len(self.joints) - 1:
            k, tau = len(self.joints) - 1, t - self.pause_start(len(self.joints) - 1)
        else:
            tau = t - self.pause_start(k)
        if tau > self.pause_s and k < len(self.joints) - 1:
            u = (tau - self.pause_s) / self.move_s
            s = 0.5 - 0.5 * math.cos(math.pi * u)
            return self.joints[k] + s * (self.joints[k + 1] - self.joints[k])
        settle = np.zeros(4)
        if k > 0:
            # The arm overshoots and settles: 0.1 deg (0.1 mm) decaying with 80 ms at 6 Hz.
            step = self.joints[k] - self.joints[k - 1]
            amplitude = 0.002 * step / max(1e-9, np.linalg.norm(step[[0, 1, 3]]))
            settle = amplitude * math.exp(-tau / 0.08) * math.cos(2 * math.pi * 6.0 * tau)
        return self.joints[k] + settle

    def rest_pose(self, k):
        return rcm_pose(self.joints[k])

    def left_T_target(self, base_T_effector):
        return inverse(self.effector_T_left).dot(inverse(base_T_effector)).dot(self.base_T_target)

    def camera_noise(self):
        return transform(rotvec(np.radians(self.rng.normal(0, self.noise_deg, 3))),
                         self.rng.normal(0, 1, 3) * self.noise_mm * 1e-3)

    def write(self, bag_path, truth_path, wild_first_pauses=(2, 5, 9)):
        import rosbag
        import rospy
        from geometry_msgs.msg import PoseStamped, TransformStamped
        from tf2_msgs.msg import TFMessage

        def tf_msg(T, parent, child, stamp):
            m = TransformStamped()
            m.header.stamp, m.header.frame_id, m.child_frame_id = rospy.Time.from_sec(stamp), parent, child
            m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = T[:3, 3]
            q = quaternion_xyzw(T[:3, :3])
            m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z, m.transform.rotation.w = q
            return m

        def pose_msg(T, frame, stamp):
            m = PoseStamped()
            m.header.stamp, m.header.frame_id = rospy.Time.from_sec(stamp), frame
            m.pose.position.x, m.pose.position.y, m.pose.position.z = T[:3, 3]
            q = quaternion_xyzw(T[:3, :3])
            m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = q
            return m

        rng = self.rng
        t0, t1 = self.start_s - 0.5, self.end() + 0.5
        messages = []  # (record time, topic, message, connection header)
        statics = TFMessage([tf_msg(self.left_T_right, FRAMES['left'], FRAMES['right'], t0)])
        # Latched, as a recorded /tf_static is (rosbag play then latches it too).
        latched = {'topic': '/tf_static', 'type': statics._type, 'md5sum': statics._md5sum,
                   'message_definition': statics._full_text, 'latching': '1', 'callerid': '/dvrk_like_bag'}
        messages.append((t0, '/tf_static', statics, latched))
        # Encoder jitter: jitter_deg on every rotary joint (jitter_deg mm on the insertion), every sample.
        j = math.radians(self.jitter_deg)
        jitter = np.array([j, j, 1e-3 * self.jitter_deg, j])
        n_tf = int(math.floor((t1 - t0) * self.tf_rate_hz))
        for i in range(n_tf + 1):
            t = t0 + i / self.tf_rate_hz
            joints = self.joints_at(t) + rng.normal(0, 1, 4) * jitter
            m = TFMessage([tf_msg(rcm_pose(joints), FRAMES['base'], FRAMES['effector'], t)])
            messages.append((t + 0.0005 + rng.uniform(0, 0.0005), '/tf', m, None))

        glitches = []
        # The settling is nearly over: the first observation after this is the pause's first still one.
        still_after_s = 0.2
        first_still = {}
        for k in wild_first_pauses:
            if k < len(self.joints):
                first_still[k] = self.pause_start(k) + still_after_s
        # The cameras stop 0.25 s before the robot poses: every observation is covered by them (its window too).
        n_cam = int(math.floor((t1 - 0.25 - self.start_s) * self.camera_rate_hz))
        observations = {'left': 0, 'right': 0}
        for i in range(n_cam + 1):
            capture = self.start_s + 0.007 + i / self.camera_rate_hz
            base_T_effector = rcm_pose(self.joints_at(capture))
            left = self.left_T_target(base_T_effector).dot(self.camera_noise())
            right = inverse(self.left_T_right).dot(self.left_T_target(base_T_effector)).dot(self.camera_noise())
            stamps = {'left': capture, 'right': capture + 0.002}
            poses = {'left': left, 'right': right}
            for k, t_first in first_still.items():
                if t_first <= capture < t_first + 1.0 / self.camera_rate_hz:
                    poses['left'] = poses['left'].copy()
                    poses['left'][2, 3] += 0.5
                    glitches.append({'stamp': float(stamps['left']), 'camera': 'left', 'kind': 'wild_first'})
            if rng.uniform() < 0.01 and not any(g['stamp'] == stamps['left'] for g in glitches):
                poses['left'] = poses['left'].copy()
                poses['left'][2, 3] += 0.5
                glitches.append({'stamp': float(stamps['left']), 'camera': 'left', 'kind': 'wild'})
            for side in ('left', 'right'):
                m = pose_msg(poses[side], FRAMES[side], stamps[side])
                if rng.uniform() < 0.01:
                    m.pose.position.x = float('nan')
                    glitches.append({'stamp': float(stamps[side]), 'camera': side, 'kind': 'nan'})
                record = stamps[side] + self.latency_s + rng.uniform(0, 0.004)
                messages.append((record, TOPICS[side], m, None))
                observations[side] += 1

        messages.sort(key=lambda m: m[0])
        with rosbag.Bag(bag_path, 'w') as bag:
            for record, topic, msg, header in messages:
                if header:
                    bag.write(topic, msg, rospy.Time.from_sec(record), connection_header=header)
                else:
                    bag.write(topic, msg, rospy.Time.from_sec(record))
        truth = {
            'seed_note': 'numpy default_rng',
            'frames': FRAMES, 'topics': TOPICS,
            'hand_eye': pose_yaml(self.effector_T_left),  # ECM -> camera_left
            'left_T_right': pose_yaml(self.left_T_right),
            'base_T_target': pose_yaml(self.base_T_target),
            'pauses': [{'start': float(self.pause_start(k)), 'end': float(self.pause_start(k) + self.pause_s),
                        'robot': pose_yaml(self.rest_pose(k))} for k in range(len(self.joints))],
            'glitches': glitches,
            'observations': observations,
            'camera_noise': {'rotation_deg': self.noise_deg, 'translation_mm': [float(v) for v in self.noise_mm]},
            'first_time': float(messages[0][0]), 'last_time': float(messages[-1][0]),
        }
        with open(truth_path, 'w') as f:
            yaml.safe_dump(truth, f, default_flow_style=None)
        return truth


def node_params(mode='auto'):
    """The calibrator's parameters for this session (the defaults otherwise)."""
    return {'setup': 'eye_in_hand', 'robot_base_frame': FRAMES['base'], 'robot_effector_frame': FRAMES['effector'],
            'camera_frame': FRAMES['left'], 'camera_right_frame': FRAMES['right'], 'target_frame': FRAMES['target'],
            'robot_source': 'tf', 'target_source': 'topic', 'target_pose_topic': TOPICS['left'],
            'target_pose_right_topic': TOPICS['right'], 'mode': mode}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--out', required=True, help='bag file to write')
    parser.add_argument('--truth', required=True, help='truth YAML file to write')
    parser.add_argument('--seed', type=int, default=7, help='random seed (default 7)')
    parser.add_argument('--poses', type=int, default=12, help='pauses (default 12)')
    parser.add_argument('--jitter-deg', type=float, default=0.004,
                        help='encoder jitter of every joint, deg (mm for the insertion; default 0.004)')
    parser.add_argument('--params', help='also write the calibrator parameters for the session here')
    args = parser.parse_args()
    truth = Session(seed=args.seed, poses=args.poses, jitter_deg=args.jitter_deg).write(args.out, args.truth)
    if args.params:
        with open(args.params, 'w') as f:
            yaml.safe_dump(node_params(), f)
    print('%s: %d pauses, %d left and %d right observations, %d glitched messages' % (
        args.out, len(truth['pauses']), truth['observations']['left'], truth['observations']['right'],
        len(truth['glitches'])))


if __name__ == '__main__':
    main()
