#!/usr/bin/python3
"""Bad input to the live node, one case at a time: each kind of bad message is rejected and counted under
its reason on ~status, too few samples and degenerate motions give success: false with the reason, corrupt
and mismatched samples files are refused without touching the current samples, and the node keeps
running through all of it. The robot pose comes as TransformStamped, the target pose as PoseStamped."""
import math
import os
import shutil
import sys
import tempfile
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TransformStamped

from handeye_ata.transforms import make_T as make, matrix_quaternion, rot

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import NodeProcess, StatusWatcher, find_exe, load_yaml, package_dir, run, wait_for  # noqa

from handeye_ata.srv import ComputeHandEye, ComputeHandEyeRequest, FileOperation, ListSamples, RemoveSample  # noqa
from std_srvs.srv import Trigger  # noqa: E402

NODE = 'bad_input_calibrator'


def rot_z(deg):
    return rot([0, 0, 1], math.radians(deg))


# A camera 10 cm in front of the effector, looking along its z; the target fixed 40 cm away in the base.
EFFECTOR_T_CAMERA = make(rot_z(90), [0.0, 0.02, 0.1])
BASE_T_TARGET = make(np.eye(3), [0.5, 0.0, 0.0])


class BadInput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_bad_input')
        cls.dir = tempfile.mkdtemp(prefix='handeye_bad_input_')
        cls.samples_file = os.path.join(cls.dir, 'samples.yaml')
        params = {'setup': 'eye_in_hand', 'robot_base_frame': 'base', 'robot_effector_frame': 'tool',
                  'camera_frame': 'camera', 'target_frame': 'target', 'robot_source': 'topic',
                  'robot_pose_topic': '/bad_input/robot_pose', 'target_pose_topic': '/bad_input/target_pose',
                  'mode': 'auto', 'status_rate_hz': 20.0, 'take_timeout_s': 0.5, 'samples_file': cls.samples_file,
                  'result_file': os.path.join(cls.dir, 'result.yaml'),
                  'solver_config': os.path.join(package_dir(), 'config', 'calibration.yaml'),
                  # A sample per observation (its pause ends with it): this test is about bad input, not pauses.
                  'pause_max_observations': 1, 'pause_min_observations': 1}
        cls.node = NodeProcess('handeye_calibrator', NODE, params, cls.dir)
        cls.robot = rospy.Publisher('/bad_input/robot_pose', TransformStamped, queue_size=5000)
        cls.camera = rospy.Publisher('/bad_input/target_pose', PoseStamped, queue_size=100)
        wait_for(lambda: cls.robot.get_num_connections() > 0 and cls.camera.get_num_connections() > 0, 30,
                 'the node to subscribe')
        cls.status = StatusWatcher('/%s/status' % NODE)
        cls.status.wait(lambda s: True, 10, 'a status message')
        cls.clock = rospy.get_time() + 1.0  # stamps of the next burst; the node runs on wall time

    @classmethod
    def tearDownClass(cls):
        cls.node.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    # ---- helpers ----
    def publish_robot(self, base_T_effector_at, t0, t1, rate=200.0, frame='base'):
        n = int(round((t1 - t0) * rate))
        for k in range(n + 1):
            t = t0 + k / rate
            T = base_T_effector_at(t)
            m = TransformStamped()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id, m.child_frame_id = frame, 'tool'
            m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = T[:3, 3]
            (m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z,
             m.transform.rotation.w) = matrix_quaternion(T[:3, :3])
            self.robot.publish(m)

    def publish_camera(self, base_T_effector, stamp, mutate=None):
        C = np.linalg.inv(EFFECTOR_T_CAMERA) @ np.linalg.inv(base_T_effector) @ BASE_T_TARGET  # Eq. 25
        m = PoseStamped()
        m.header.stamp = rospy.Time.from_sec(stamp)
        m.header.frame_id = 'camera'
        m.pose.position.x, m.pose.position.y, m.pose.position.z = C[:3, 3]
        (m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
         m.pose.orientation.w) = matrix_quaternion(C[:3, :3])
        if mutate:
            mutate(m)
        self.camera.publish(m)

    def still_sample(self, base_T_effector):
        """A burst of robot poses at one pose and one camera observation in its middle: a valid pair."""
        tc = self.__class__.clock
        self.__class__.clock += 1.0
        self.publish_robot(lambda t: base_T_effector, tc - 0.4, tc + 0.2)
        self.publish_camera(base_T_effector, tc)
        return tc

    def expect_count(self, field, value, what):
        self.status.wait(lambda s: getattr(s, field) == value, 10, what)

    def compute(self, **request):
        return rospy.ServiceProxy('/compute_handeye', ComputeHandEye)(ComputeHandEyeRequest(**request))

    def samples_on_disk(self):
        return len(load_yaml(self.samples_file)['samples'])

    # ---- cases, in order ----
    def test_00_before_any_message_the_status_names_what_it_waits_for(self):
        s = self.status.last
        self.assertEqual(s.robot_poses, 0)
        self.assertFalse(s.robot_still)
        self.assertEqual(list(s.waiting_for),
                         ['robot poses on /bad_input/robot_pose (geometry_msgs/PoseStamped or TransformStamped, '
                          'frame base)',
                          'target poses on /bad_input/target_pose (geometry_msgs/PoseStamped, TransformStamped, '
                          'PoseWithCovarianceStamped or handeye_ata/TargetDetection, frame camera)'])
        code, out = run([find_exe('handeye_client'), '--node', '/' + NODE, 'status'])
        self.assertEqual(code, 0, out)
        self.assertIn('robot no pose yet', out)  # not "moving": nothing has come
        self.assertIn('waiting for robot poses on /bad_input/robot_pose', out)

    def test_01_bad_messages_are_rejected_by_reason(self):
        P0 = make(np.eye(3), [0.3, 0.0, 0.2])
        tc = self.still_sample(P0)
        self.expect_count('samples', 1, 'the first valid sample')

        def nan(m):
            m.pose.position.y = float('nan')
        self.publish_camera(P0, tc + 0.05, nan)
        self.expect_count('rejected_not_finite', 1, 'a NaN camera pose to be rejected')

        def scale(m):
            m.pose.orientation.w *= 1.5
        self.publish_camera(P0, tc + 0.06, scale)
        self.expect_count('rejected_non_unit_quaternion', 1, 'a non-unit quaternion to be rejected')
        self.assertIn('quaternion norm', self.status.last.last_rejection)

        self.publish_camera(P0, tc - 0.4)  # 0.6 s behind the newest robot pose
        self.expect_count('rejected_stale', 1, 'a stale camera pose to be rejected')

        # Robot poses with NaN or a bad quaternion are counted and kept out.
        def bad_robot(t):
            T = P0.copy()
            T[0, 3] = float('nan')
            return T
        self.publish_robot(bad_robot, tc + 0.3, tc + 0.3)
        self.expect_count('robot_poses_rejected', 1, 'a NaN robot pose to be rejected')

        # A 0.3 s hole in the robot poses around the stamp.
        t = self.__class__.clock
        self.__class__.clock += 1.0
        self.publish_robot(lambda _: P0, t - 0.4, t - 0.15)
        self.publish_robot(lambda _: P0, t + 0.15, t + 0.4)
        self.publish_camera(P0, t)
        self.expect_count('rejected_gap_too_large', 1, 'an observation inside a robot gap')

        # The robot turning at 30 deg/s.
        t = self.__class__.clock
        self.__class__.clock += 1.0
        self.publish_robot(lambda s: make(rot_z(30.0 * (s - t)), [0.3, 0.0, 0.2]), t - 0.4, t + 0.4)
        self.publish_camera(make(np.eye(3), [0.3, 0.0, 0.2]), t)
        self.expect_count('rejected_moving', 1, 'an observation while the robot moves')

        # No robot pose after the stamp: the observation waits for them, whatever the clock; once the camera's stamps
        # are max_wait_s (0.5 s) past it with still none, it is decided: extrapolation. (The later one waits in turn;
        # the next test's robot poses decide it.)
        t = self.__class__.clock
        self.__class__.clock += 2.0
        self.publish_camera(P0, t)
        time.sleep(1.0)
        self.assertEqual(self.status.last.rejected_extrapolation, 0)
        self.assertEqual(self.status.last.pending, 1)
        self.publish_camera(P0, t + 0.55)
        self.expect_count('rejected_extrapolation', 1, 'an observation with no robot pose after it')
        self.assertIn('extrapolation', self.status.last.last_rejection)
        self.assertEqual(self.status.last.samples, 1)
        self.assertTrue(self.node.alive())

    def test_02_too_few_samples_fail_with_the_reason(self):
        r = self.compute()
        self.assertFalse(r.success)
        self.assertIn('at least 3 samples', r.message)
        self.still_sample(make(rot_z(15), [0.32, 0.01, 0.2]))
        self.expect_count('samples', 2, 'the second sample')
        r = self.compute()
        self.assertFalse(r.success)
        self.assertIn('got 2', r.message)

    def test_03_degenerate_motions_fail_with_the_reason(self):
        # Every sample rotated about the same (z) axis: the rotation axes are parallel.
        self.still_sample(make(rot_z(30), [0.29, 0.02, 0.21]))
        self.still_sample(make(rot_z(45), [0.31, -0.01, 0.19]))
        self.expect_count('samples', 4, 'four samples')
        self.assertLess(self.status.last.axis_spread_deg, 1.0)
        self.assertTrue(any('one direction' in w for w in self.status.last.warnings), self.status.last.warnings)
        r = self.compute()
        self.assertFalse(r.success)
        self.assertIn('parallel', r.message)
        r = self.compute(method='nonsense')
        self.assertFalse(r.success)
        self.assertIn('bad request', r.message)
        self.assertIn('nonsense', r.message)
        self.assertTrue(self.node.alive())

    def test_04_corrupt_and_mismatched_files_are_refused(self):
        load = rospy.ServiceProxy('/%s/load_samples' % NODE, FileOperation)
        corrupt = os.path.join(self.dir, 'corrupt.yaml')
        with open(corrupt, 'w') as f:
            f.write('format: handeye_ata/samples-1\nsetup: eye_in_hand\nsamples: [{robot: {translation: [1, 2')
        r = load(corrupt)
        self.assertFalse(r.success)
        self.assertIn('corrupt.yaml', r.message)
        self.assertIn('invalid YAML', r.message)
        mismatched = os.path.join(self.dir, 'eye_on_base.yaml')
        with open(mismatched, 'w') as f:
            f.write('format: handeye_ata/samples-1\nsetup: eye_on_base\n'
                    'frames: {robot_base: base, robot_effector: tool, camera: camera, target: target}\n'
                    'samples:\n  - robot: {translation: [0, 0, 0], rotation: [0, 0, 0, 1]}\n'
                    '    camera: {translation: [0, 0, 0.3], rotation: [0, 0, 0, 1]}\n')
        r = load(mismatched)
        self.assertFalse(r.success)
        self.assertIn('setup is eye_on_base', r.message)
        r = load(os.path.join(self.dir, 'does_not_exist.yaml'))
        self.assertFalse(r.success)
        self.assertIn('cannot open', r.message)
        listed = rospy.ServiceProxy('/%s/list_samples' % NODE, ListSamples)()
        self.assertEqual(len(listed.samples), 4)
        self.assertEqual(self.samples_on_disk(), 4)

    def test_05_remove_and_take_report_failures(self):
        remove = rospy.ServiceProxy('/%s/remove_sample' % NODE, RemoveSample)
        r = remove(99)
        self.assertFalse(r.success)
        self.assertIn('no sample 99', r.message)
        r = remove(0)
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.samples, 3)
        self.assertEqual(self.samples_on_disk(), 3)
        r = rospy.ServiceProxy('/%s/take_sample' % NODE, Trigger)()  # no new data: times out with the reason
        self.assertFalse(r.success)
        self.assertIn('no valid pair within', r.message)
        self.assertTrue(self.node.alive())
        self.assertNotIn('FATAL', self.node.output())

    def test_06_the_terminal_client_reports_the_same(self):
        client = [find_exe('handeye_client'), '--node', '/' + NODE]
        code, out = run(client + ['--help'])
        self.assertEqual(code, 0, out)
        for command in ('take', 'compute', 'save', 'status', 'list', 'remove', 'reset'):
            self.assertIn(command, out)
        code, out = run(client + ['status'])
        self.assertEqual(code, 0, out)
        self.assertIn('mode auto: 3 samples', out)
        self.assertIn('moving 1', out)
        code, out = run(client + ['list'])
        self.assertEqual(code, 0, out)
        self.assertEqual(len([line for line in out.splitlines() if 'stamp' in line]), 3)
        code, out = run(client + ['compute'])
        self.assertEqual(code, 1, out)
        self.assertIn('parallel', out)
        code, out = run(client + ['remove', '99'])
        self.assertEqual(code, 1, out)
        code, out = run(client + ['save'])  # no result yet
        self.assertEqual(code, 1, out)
        self.assertIn('no calibration computed yet', out)
        code, out = run(client + ['save-samples', os.path.join(self.dir, 'copy.yaml')])
        self.assertEqual(code, 0, out)
        self.assertEqual(len(load_yaml(os.path.join(self.dir, 'copy.yaml'))['samples']), 3)
        code, out = run([find_exe('handeye_client'), '--node', '/nobody', '--timeout', '0.5', 'take'])
        self.assertEqual(code, 2, out)
        self.assertIn('not available', out)

    def test_07_frames_of_the_messages_are_checked(self):
        self.assertEqual(list(self.status.last.waiting_for), [])
        # Robot poses in another base (a dVRK ECM on setup joints reports measured_cp in Cart): used, with a warning
        # that lasts as long as they come so.
        P = make(rot_z(60), [0.3, 0.02, 0.2])
        t = self.__class__.clock
        self.__class__.clock += 1.0
        self.publish_robot(lambda _: P, t - 0.4, t + 0.2, frame='Cart')
        warned = self.status.wait(lambda s: any('in frame Cart, not robot_base_frame base' in w for w in s.warnings),
                                  10, 'the warning on the robot frame')
        self.assertTrue(any('set robot_base_frame to Cart' in w for w in warned.warnings), warned.warnings)
        self.assertIn('in frame Cart, not robot_base_frame base', self.node.output())  # and in the log
        self.publish_robot(lambda _: P, t + 0.21, t + 0.4, frame='/base')  # gscam-style name of the right frame
        self.status.wait(lambda s: not any('frame Cart' in w for w in s.warnings), 10, 'the warning to go')
        # A target pose in another frame than the camera's: rejected and counted (transform_target_poses: false).
        before = self.status.last.rejected_wrong_frame

        def other_frame(m):
            m.header.frame_id = 'world'
        self.publish_camera(P, t, other_frame)
        self.expect_count('rejected_wrong_frame', before + 1, 'a target pose in frame world to be rejected')
        self.assertIn('is in frame world, not the camera frame camera', self.status.last.last_rejection)
        code, out = run([find_exe('handeye_client'), '--node', '/' + NODE, 'status'])
        self.assertIn('wrong_frame 1', out)

    def test_08_an_unstamped_pose_topic_is_refused_by_name(self):
        from geometry_msgs.msg import Pose
        name = 'bad_input_unstamped'
        params = {'robot_source': 'topic', 'robot_pose_topic': '/bad_input/position_cartesian_current',
                  'target_pose_topic': '/bad_input/unstamped_target', 'status_rate_hz': 20.0,
                  'samples_file': os.path.join(self.dir, 'unstamped.yaml'),
                  'result_file': os.path.join(self.dir, 'unstamped_result.yaml')}
        node = NodeProcess('handeye_calibrator', name, params, self.dir)
        try:
            pub = rospy.Publisher('/bad_input/position_cartesian_current', Pose, queue_size=10)
            status = StatusWatcher('/%s/status' % name)
            wait_for(lambda: pub.get_num_connections() > 0, 30, 'the node to subscribe')
            m = Pose()
            m.orientation.w = 1.0

            def refused():
                pub.publish(m)
                s = status.last
                return s is not None and any('geometry_msgs/Pose, which carries no stamp' in w for w in s.warnings)
            wait_for(refused, 20, 'the Pose topic to be refused in the status', interval=0.2)
            self.assertEqual(status.last.robot_poses, 0)
            self.assertIn('robot_source: tf', [w for w in status.last.warnings if 'no stamp' in w][0])
            self.assertIn('carries no stamp', node.output())
            self.assertTrue(node.alive())
        finally:
            node.kill()


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'bad_input', BadInput)
