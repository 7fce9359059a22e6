#!/usr/bin/python3
"""Guided collection end to end, short: launch/demo_auto.launch (crtk_arm_sim: the ecm profile's arm with CRTK
topics and rendered stereo images; target_detector; handeye_calibrator with the next-best pose; auto_collect) with
an arm whose STALL-th and (STALL + 2)-th move_jp never complete (a pose's move is split into several move_jp of at
most max_step). The arm must not move before ~start; ~suggest_next_pose before any sample says so; auto_collect
takes a sample at the start pose and at each suggested pose it reaches, calibrating from the third, every move_jp
within the joint limits and max_step, then times out on the stalled move_jp with a clear message and the arm holds;
the suggestion is then published (~next_pose, the rviz marker, the ~status line that handeye_client prints) and
/compute_handeye reports its gain; a second run is halted by ~stop; a taught workspace of fewer than 4 corners is a
clear error; every node keeps running."""
import os
import shutil
import sys
import tempfile
import time
import unittest

import numpy as np
import rospy
import rostest
import yaml
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import LaunchProcess, StatusWatcher, find_exe, from_yaml, package_dir, pose_error, \
    run, wait_for  # noqa: E402

from handeye_ata.simulation.settings import load_settings  # noqa: E402
from handeye_ata.srv import ComputeHandEye, ListSamples, SuggestNextPose  # noqa: E402

STALL = 20         # the move_jp that never completes (counted from 1); the next is the hold, then the second run's
TIMEOUT_S = 4.0    # auto_collect's move_timeout_s
with open(os.path.join(package_dir(), 'config', 'auto_collect.yaml')) as f:
    LIMITS = yaml.safe_load(f)
# Error of the short run's stereo result against the truth (a few samples: measured below 0.2 deg, 0.3 mm on seed 1);
# a bound for a short run, not an accuracy claim.
MAX_ROTATION_DEG = 1.0
MAX_TRANSLATION_MM = 1.5
LIMITS_NAMES = ['outer_yaw', 'outer_pitch', 'insertion', 'outer_roll']  # measured_js of dVRK 2.0-2.2


class AutoCollect(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_auto_collect')
        cls.dir = tempfile.mkdtemp(prefix='handeye_auto_collect_')
        cls.samples_file = os.path.join(cls.dir, 'samples.yaml')
        cls.result_file = os.path.join(cls.dir, 'result.yaml')
        cls.lines = []
        rospy.Subscriber('/auto_collect/status', String, lambda m: cls.lines.append(m.data), queue_size=100)
        cls.joints = []
        rospy.Subscriber('/ECM/measured_js', JointState, lambda m: cls.joints.append(list(m.position)), queue_size=10)
        cls.commands = []
        rospy.Subscriber('/ECM/move_jp', JointState, lambda m: cls.commands.append(list(m.position)), queue_size=100)
        cls.status = StatusWatcher('/handeye_calibrator/status')
        cls.launch = LaunchProcess('demo_auto.launch', {
            'samples_file': cls.samples_file, 'result_file': cls.result_file, 'output': 'log',
            'sim_args': '--stall-moves %d %d' % (STALL, STALL + 2), 'move_timeout_s': TIMEOUT_S,
            'pose_budget': 20}, cls.dir, 'demo_auto')
        for service in ('/auto_collect/start', '/handeye_calibrator/suggest_next_pose', '/compute_handeye'):
            rospy.wait_for_service(service, timeout=90)
        wait_for(lambda: len(cls.joints) > 10, 60, 'measured_js')

    @classmethod
    def tearDownClass(cls):
        cls.launch.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def done(self, after):
        return wait_for(lambda: next((x for x in self.lines[after:] if x.startswith('done: ')), None), 240,
                        'auto_collect to finish')

    def test_collection(self):
        # Nothing moves before ~start, and a suggestion before any sample says why there is none.
        first = list(self.joints[-1])
        time.sleep(1.0)
        self.assertLess(np.max(np.abs(np.array(self.joints[-1]) - first)), 0.005)
        r = rospy.ServiceProxy('/handeye_calibrator/suggest_next_pose', SuggestNextPose)()
        self.assertFalse(r.success)
        self.assertIn('no sample yet', r.message)

        start = rospy.ServiceProxy('/auto_collect/start', Trigger)
        wait_for(lambda: start().success, 30, 'auto_collect to start (the arm enabled and homed)')
        end = self.done(0)
        # The start pose and every suggested pose reached were sampled; a move_jp then never completed.
        self.assertIn('did not complete within %.1f s' % TIMEOUT_S, end)
        self.assertIn('the arm holds where it is', end)
        moving = [x for x in self.lines if x.startswith('moving to pose')]
        samples = rospy.ServiceProxy('/handeye_calibrator/list_samples', ListSamples)().samples
        self.assertEqual(len(samples), len(moving), self.lines)  # the start pose's, not the unreached last one's
        self.assertGreaterEqual(len(samples), 4, self.lines)
        self.assertIn('%d samples' % len(samples), end)
        # STALL move_jp and the hold; each within the joint limits and at most max_step (plus the settling
        # tolerance the next move starts from) from the one before, the first from where the arm was.
        wait_for(lambda: len(self.commands) >= STALL + 1, 10, 'the hold after the stalled move_jp')
        self.assertEqual(len(self.commands), STALL + 1)
        lower, upper = np.array(LIMITS['joint_lower']), np.array(LIMITS['joint_upper'])
        step, tolerance = np.array(LIMITS['max_step']), np.array(LIMITS['tolerance'])
        previous = np.array(first)
        for k, q in enumerate(self.commands[:STALL]):
            q = np.array(q)
            self.assertTrue(np.all(q >= lower - 1e-9) and np.all(q <= upper + 1e-9), (k, q))
            self.assertTrue(np.all(np.abs(q - previous) <= step + tolerance + 1e-9), (k, q, previous))
            previous = q
        result = yaml.safe_load(open(self.result_file))
        self.assertEqual(result['samples_used'], len(samples))
        truth = load_settings().get('hand_eye', 'pose')
        rot_deg, trans_mm = pose_error(from_yaml(result['transform']), truth)
        self.assertLess(rot_deg, MAX_ROTATION_DEG)
        self.assertLess(trans_mm, MAX_TRANSLATION_MM)
        # A suggestion now comes from the calibration, with its predicted 1-sigma.
        r = rospy.ServiceProxy('/handeye_calibrator/suggest_next_pose', SuggestNextPose)()
        self.assertTrue(r.success, r.message)
        self.assertTrue(r.from_result)
        self.assertEqual(list(r.joint_names), LIMITS_NAMES)
        self.assertEqual(len(r.joint_positions), 4)
        self.assertGreater(r.in_view, 0)
        self.assertLessEqual(max(r.sigma_rotation_deg_after), max(r.sigma_rotation_deg) + 1e-9)
        # It is published: ~next_pose (latched, in the robot base frame), the ghost frustum, the ~status line.
        pose = rospy.wait_for_message('/handeye_calibrator/next_pose', PoseStamped, timeout=10)
        self.assertEqual(pose.header.frame_id, 'ECM_base')
        self.assertAlmostEqual(pose.pose.position.z, r.pose.pose.position.z, places=9)
        marker = rospy.wait_for_message('/handeye_calibrator/next_pose_marker', Marker, timeout=10)
        self.assertEqual(marker.type, Marker.LINE_LIST)
        self.assertEqual(len(marker.points), 16)  # 4 edges from the apex, 4 around the far face
        s = self.status.wait(lambda m: 'predicted 1-sigma' in m.next_pose_hint, 20, 'the next pose in ~status')
        self.assertGreater(max(s.predicted_sigma_rotation_deg), 0.0)
        code, out = run([find_exe('handeye_client'), '--node', '/handeye_calibrator', 'status'])
        self.assertEqual(code, 0, out)
        self.assertRegex(out, r'next pose: .*(yaw|pitch|insertion|roll) [+-][0-9.]+ (deg|mm).*predicted 1-sigma')
        code, out = run([find_exe('handeye_client'), '--node', '/handeye_calibrator', 'next'])
        self.assertEqual(code, 0, out)
        self.assertRegex(out, r'joints: outer_yaw -?[0-9.]+, outer_pitch -?[0-9.]+, insertion [0-9.]+, outer_roll')
        self.assertIn('in ECM_base', out)
        # /compute_handeye says whether more samples would help (the best next pose's gain).
        c = rospy.ServiceProxy('/compute_handeye', ComputeHandEye)()
        self.assertTrue(c.success, c.message)
        self.assertGreater(c.next_pose_gain, 0.0)
        self.assertTrue(c.more_samples_help)  # far from the 0.05 deg goal after a few samples
        self.assertIn('predicted 1-sigma', c.next_pose_hint)

        # A second run is halted by ~stop while its move never completes.
        after = len(self.lines)
        self.assertTrue(start().success)
        wait_for(lambda: any(x.startswith('moving to pose') for x in self.lines[after:]), 60, 'the second run to move')
        stop = rospy.ServiceProxy('/auto_collect/stop', Trigger)()
        self.assertTrue(stop.success)
        self.assertIn('stopped', stop.message)
        self.assertIn('done: stopped', self.done(after))

        # A taught workspace of fewer than 4 corners is a clear error; the calibrator keeps answering.
        teach = rospy.ServiceProxy('/handeye_calibrator/teach_corner', Trigger)()
        self.assertTrue(teach.success, teach.message)
        self.assertIn('at least 4 are needed', teach.message)
        r = rospy.ServiceProxy('/handeye_calibrator/suggest_next_pose', SuggestNextPose)()
        self.assertFalse(r.success)
        self.assertIn('taught workspace: 1 point; at least 4', r.message)
        self.assertTrue(self.launch.alive())


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'test_auto_collect', AutoCollect)
