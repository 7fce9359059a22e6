#!/usr/bin/python3
"""Guided collection end to end, short: launch/demo_auto.launch (crtk_arm_sim: the ecm profile's arm with CRTK
topics and rendered stereo images; target_detector; handeye_calibrator with the next-best pose; auto_collect) with
an arm whose 5th and 7th moves never complete. The arm must not move before ~start; ~suggest_next_pose before any
sample says so; auto_collect takes a sample at the start pose and at 4 suggested poses, calibrating from the third,
then times out on the stalled move_jp with a clear message and the arm holds; a second run is halted by ~stop; a
taught workspace of fewer than 4 corners is a clear error; every node keeps running."""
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
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from std_srvs.srv import Trigger

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import LaunchProcess, from_yaml, pose_error, wait_for  # noqa: E402

from handeye_ata.simulation.settings import load_settings  # noqa: E402
from handeye_ata.srv import ListSamples, SuggestNextPose  # noqa: E402

MOVES = 4          # moves that complete; the next one stalls, then the hold, then the second run's stalls
TIMEOUT_S = 4.0    # auto_collect's move_timeout_s
# Error of the 5-sample stereo result against the truth: measured 0.12 deg, 0.16 mm on this seed (seed 1); a bound
# for a short run of 5 samples, not an accuracy claim.
MAX_ROTATION_DEG = 1.0
MAX_TRANSLATION_MM = 1.5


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
        cls.launch = LaunchProcess('demo_auto.launch', {
            'samples_file': cls.samples_file, 'result_file': cls.result_file, 'output': 'log',
            'sim_args': '--stall-moves %d %d' % (MOVES + 1, MOVES + 3), 'move_timeout_s': TIMEOUT_S,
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
        # The start pose and 4 suggested poses were sampled; the 5th move_jp never completed.
        self.assertIn('did not complete within %.1f s' % TIMEOUT_S, end)
        self.assertIn('5 samples', end)
        moving = [x for x in self.lines if x.startswith('moving to pose')]
        self.assertEqual(len(moving), MOVES + 1, self.lines)
        samples = rospy.ServiceProxy('/handeye_calibrator/list_samples', ListSamples)().samples
        self.assertEqual(len(samples), MOVES + 1)
        result = yaml.safe_load(open(self.result_file))
        self.assertEqual(result['samples_used'], MOVES + 1)
        truth = load_settings().get('hand_eye', 'pose')
        rot_deg, trans_mm = pose_error(from_yaml(result['transform']), truth)
        self.assertLess(rot_deg, MAX_ROTATION_DEG)
        self.assertLess(trans_mm, MAX_TRANSLATION_MM)
        # A suggestion now comes from the calibration, with its predicted 1-sigma.
        r = rospy.ServiceProxy('/handeye_calibrator/suggest_next_pose', SuggestNextPose)()
        self.assertTrue(r.success, r.message)
        self.assertTrue(r.from_result)
        self.assertEqual(len(r.joint_positions), 4)
        self.assertGreater(r.in_view, 0)
        self.assertLessEqual(max(r.sigma_rotation_deg_after), max(r.sigma_rotation_deg) + 1e-9)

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
