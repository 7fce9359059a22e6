"""A simulated CRTK arm: the ECM of a session profile as a dVRK 2.2 publishes it, so that guided collection
(auto_collect) runs without hardware.

It answers move_jp (sensor_msgs/JointState) with a smooth joint-space move (is_busy while it lasts), publishes
measured_js and measured_cp (PoseStamped in the base frame) at robot.rate_hz, operating_state (typed
crtk_msgs/OperatingState on the wire, field for field handeye_ata/OperatingState) on every change and at 1 Hz, TF
base -> effector and the stereo calibration's TF left -> right, and, while still, the raw stereo images of the
target at the pose it really reached (render_target; the reported joints and pose carry the profile's kinematic
error: a per-pose error drawn at each arrival, the bias and a per-message jitter) with their camera_info.
"""
import math
import os
import shutil
import tempfile
import threading
import time

import numpy as np

from handeye_ata.simulation.bag import image_msgs, pose_msg, render_poses, transform_msg
from handeye_ata.simulation.session import Session, smooth
from handeye_ata.simulation.settings import SimulationError
from handeye_ata.transforms import perturb


RENDER_AFTER_S = 0.3  # s; still this long at a pose before its images are rendered


class ArmError(Exception):
    pass


def joint_limits(robot):
    """(lower, upper) of an EcmModel's ranges: yaw, pitch, insertion, roll (rad, m)."""
    return (np.array([-robot.ranges[0], -robot.ranges[1], robot.insertion[0], -robot.roll]),
            np.array([robot.ranges[0], robot.ranges[1], robot.insertion[1], robot.roll]))


class Motion(object):
    """A cosine-profile joint move from a to b taking `duration` seconds from `start`."""

    def __init__(self, a, b, start, speeds):
        self.a, self.b, self.start = np.array(a, float), np.array(b, float), start
        self.duration = max(0.05, float(np.max(np.abs(self.b - self.a) / speeds)))

    def at(self, t):
        s = smooth((t - self.start) / self.duration)
        return self.a + s * (self.b - self.a)

    def done(self, t):
        return t >= self.start + self.duration


class SimulatedArm(object):
    """The arm's state without ROS: joints, motion, kinematic error, what it reports."""

    def __init__(self, settings, seed, start=None, speeds=(0.35, 0.35, 0.02, 0.7), stall_moves=()):
        self.session = Session(settings, seed)
        if self.session.model != 'ecm':
            raise ArmError('%s: robot.model: the simulated CRTK arm is an ECM (model ecm)' % settings.source)
        self.robot = self.session.robot
        self.lower, self.upper = joint_limits(self.robot)
        self.q = np.array(start, float) if start is not None else (self.lower + self.upper) / 2
        if not np.all((self.q >= self.lower - 1e-12) & (self.q <= self.upper + 1e-12)):
            raise ArmError('start joints %s outside the joint limits' % list(self.q))
        self.speeds = np.array(speeds, float)
        self.error = self.robot.draw_error()
        self.motion = None
        self.moves = 0
        self.stall_moves = set(stall_moves)  # moves (counted from 1) that never complete (tests)
        self.lock = threading.Lock()

    def command(self, goal, now):
        """Starts a move to `goal` (4 joints); returns an error text (the arm does not move) or None."""
        goal = np.array(goal, float)
        if goal.shape != (4,) or not np.all(np.isfinite(goal)):
            return 'move_jp: expected 4 finite joint positions'
        if np.any(goal < self.lower - 1e-9) or np.any(goal > self.upper + 1e-9):
            return 'move_jp: goal %s outside the joint limits %s .. %s' % (
                np.round(goal, 4).tolist(), np.round(self.lower, 4).tolist(), np.round(self.upper, 4).tolist())
        with self.lock:
            q = self.state(now)
            self.motion = Motion(q, goal, now, self.speeds)
            self.moves += 1
        return None

    def state(self, now):
        """The true joints now (finishing a move that is over: a new kinematic error for the new pose)."""
        if self.motion is not None:
            if self.moves in self.stall_moves:
                return self.motion.at(min(now, self.motion.start + 0.3 * self.motion.duration))
            if self.motion.done(now):
                self.q = self.motion.b
                self.motion = None
                self.error = self.robot.draw_error()
            else:
                return self.motion.at(now)
        return self.q

    def busy(self):
        return self.motion is not None

    def reported(self, now):
        """(true base_T_effector, reported base_T_effector, reported joints)."""
        with self.lock:
            q = self.state(now)
            T, joints = self.robot.reported(q, self.error)
        return self.robot.pose(q), T, joints


class _ArmNode:
    """The simulated arm's topics, services and image renderer (ROS imports at construction)."""

    def __init__(self, settings, seed, render_target, start, stall_moves, camera_rate_hz):
        import rospy
        import tf2_ros
        from sensor_msgs.msg import CameraInfo, Image, JointState
        from handeye_ata.msg import OperatingState

        class CrtkOperatingState(OperatingState):
            """The same message under crtk_msgs' name, as a dVRK 2.2 publishes it (same fields, same md5sum)."""
            _type = 'crtk_msgs/OperatingState'

        self.rospy, self.JointState, self.state_type = rospy, JointState, CrtkOperatingState
        s = settings
        self.s, self.render_target, self.camera_rate_hz = s, render_target, camera_rate_hz
        self.arm = SimulatedArm(s, seed, start=start, stall_moves=stall_moves)
        session = self.arm.session
        self.base, self.effector = s.get('robot.base_frame', str), s.get('robot.effector_frame', str)
        pose_topic, joint_topic = s.get('robot.pose_topic', str), s.get('robot.joint_topic', str)
        self.namespace = joint_topic.rsplit('/', 1)[0] if joint_topic else '/ECM'
        left_frame, right_frame = s.get('camera.left_frame', str), s.get('camera.right_frame', str)

        self.js_pub = rospy.Publisher(joint_topic, JointState, queue_size=10)
        self.cp_pub = rospy.Publisher(pose_topic, type(pose_msg(np.eye(4), self.base, 0.0)), queue_size=10)
        self.state_pub = rospy.Publisher(self.namespace + '/operating_state', CrtkOperatingState, queue_size=10,
                                         latch=True)
        self.cams = [('left', session.left, left_frame)] + (
            [('right', session.right, right_frame)] if session.right else [])
        self.image_pubs = {name: (rospy.Publisher(s.get('camera.%s_image_topic' % name, str), Image, queue_size=2),
                                  rospy.Publisher(s.get('camera.%s_info_topic' % name, str), CameraInfo,
                                                  queue_size=2))
                           for name, _, _ in self.cams}
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        if session.right is not None and s.get('camera.stereo_tf', bool):
            err = s.get('camera.stereo_tf_error', length=2)
            published = perturb(session.left_T_right, session.rng.normal(0, 1, 3) * math.radians(err[0]),
                                session.rng.normal(0, 1, 3) * err[1] / 1000.0)
            self.static_tf.sendTransform([transform_msg(published, left_frame, right_frame, rospy.get_time())])
        self.infos = {'left': session.left.info_arrays(),
                      'right': session.right.info_arrays() if session.right else None}
        rospy.Subscriber(self.namespace + '/move_jp', JointState, self.on_move, queue_size=1)
        self.workdir = tempfile.mkdtemp(prefix='crtk_arm_sim_')
        self.rendered = {'q': None, 'images': None, 'error': None}
        self.render_lock = threading.Lock()

    def publish_state(self, busy):
        m = self.state_type()
        m.header.stamp = self.rospy.Time.now()
        m.state, m.is_homed, m.is_busy = 'ENABLED', True, busy
        self.state_pub.publish(m)

    def on_move(self, msg):
        names = list(self.arm.robot.joint_names)
        if msg.name and list(msg.name) != names:
            self.rospy.logerr('crtk_arm_sim: move_jp names %s, expected %s' % (list(msg.name), names))
            return
        error = self.arm.command(list(msg.position), self.rospy.get_time())
        if error:
            self.rospy.logerr('crtk_arm_sim: ' + error)
        else:
            self.publish_state(True)

    def render_loop(self):
        """Renders the images of a pose once the arm has been still there for RENDER_AFTER_S (not at the
        waypoints of a move), on a thread of its own, so that the arm's topics keep their rate meanwhile (as a real
        arm's do)."""
        arm, rospy = self.arm, self.rospy
        renders, still_q, still_since = 0, None, 0.0
        while not rospy.is_shutdown():
            time.sleep(0.05)
            now = rospy.get_time()
            with arm.lock:
                q = None if arm.busy() else arm.q.copy()
            if q is None or still_q is None or not np.array_equal(q, still_q):
                still_q, still_since = q, now
                continue
            with self.render_lock:
                done = self.rendered['q'] is not None and np.array_equal(self.rendered['q'], q)
            if done or now - still_since < RENDER_AFTER_S:
                continue
            renders += 1
            try:
                images = render_poses(arm.session, [arm.robot.pose(q)], self.workdir, self.render_target,
                                      seed_offset=renders)
            except SimulationError as e:
                rospy.logerr_throttle(10.0, 'crtk_arm_sim: %s' % e)
                continue
            with self.render_lock:
                self.rendered.update(q=q, images=images)

    def publish_arm(self, now):
        """The arm's joints, pose (topic and TF) at `now`."""
        _, T, joints = self.arm.reported(now)
        js = self.JointState()
        js.header.stamp = self.rospy.Time.from_sec(now)
        js.name = list(self.arm.robot.joint_names)
        js.position = [float(x) for x in joints]
        self.js_pub.publish(js)
        self.cp_pub.publish(pose_msg(T, self.base, now))
        self.tf.sendTransform(transform_msg(T, self.base, self.effector, now))

    def publish_images(self, images):
        stamp = self.rospy.get_time()
        for name, cam, frame in self.cams:
            image, info = image_msgs(images[name][0], cam, self.infos[name], frame, stamp)
            self.image_pubs[name][1].publish(info)
            self.image_pubs[name][0].publish(image)

    def spin(self):
        rospy, arm = self.rospy, self.arm
        renderer = threading.Thread(target=self.render_loop, name='render', daemon=True)
        renderer.start()
        rate = rospy.Rate(self.s.positive('robot.rate_hz'))
        last_state, last_state_time, last_image = None, 0.0, 0.0
        self.publish_state(False)
        try:
            while not rospy.is_shutdown():
                now = rospy.get_time()
                self.publish_arm(now)
                busy = arm.busy()
                if busy != last_state or now - last_state_time > 1.0:
                    self.publish_state(busy)
                    last_state, last_state_time = busy, now
                with self.render_lock:
                    images = self.rendered['images'] if not busy and np.array_equal(self.rendered['q'], arm.q) \
                        else None
                if images is not None and now - last_image >= 1.0 / self.camera_rate_hz:
                    last_image = now
                    self.publish_images(images)
                rate.sleep()
        except rospy.ROSInterruptException:
            pass
        finally:
            shutil.rmtree(self.workdir, ignore_errors=True)
            if os.path.isdir(self.workdir):
                rospy.logwarn('crtk_arm_sim: could not remove ' + self.workdir)


def run(settings, seed, render_target, start=None, stall_moves=(), camera_rate_hz=5.0):
    """The ROS node: runs until shutdown."""
    _ArmNode(settings, seed, render_target, start, stall_moves, camera_rate_hz).spin()
