#!/usr/bin/python3
"""A symmetric chessboard through the nodes: a short simulated da Vinci session (scripts/simulate_bag, 8 pauses of the
ECM with its roll over +-180 deg so that the detector reads the board both ways, raw stereo images of an 8 x 6
inner-corner chessboard of 2.5 mm squares, which looks the same turned by 180 deg) played with its clock through
launch/demo.launch: images -> target_detector (stereo) -> handeye_calibrator (auto mode) -> /compute_handeye.
Every detection is marked symmetric with the turn to its other reading; the samples keep the readings as detected;
the calibration turns exactly the samples read the other way from the rest (the truth says which: the detected
target pose is a half turn from the true one), every sample ends in one target frame, and the result is as accurate
as the asymmetric board's in test_end_to_end."""
import os
import shutil
import sys
import tempfile
import unittest

import numpy as np
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import (LaunchProcess, StatusWatcher, compute_and_status, from_msg, from_yaml,  # noqa: E402
                                load_yaml, play_bag, pose_error, simulate_session, wait_until_settled)

from handeye_ata.msg import TargetDetectorStatus  # noqa: E402

POSES = 8
# The session's seed: the test's ~seed (symmetric.test's `seed` argument), so that
# `rostest handeye_ata symmetric.test seed:=N` measures another.
DEFAULT_SEED = 1
# The ECM's roll over the whole turn (the default +-45 deg keeps the board one way up in every image, so that the
# detector would always give the same reading), short moves (the session is 14 s).
SESSION = ['--set', 'robot.roll_deg=180', '--set', 'session.move_s=0.6']
# A pause whose images the detector, on a machine busy with other tests, finishes too late for the calibrator
# (max_age_s) gives no sample: the checks hold for the samples there are, at least this many.
MIN_SAMPLES = POSES - 2
BOARD = 'type: chessboard\ncols: 8\nrows: 6\nsquare_size: 0.0025\n'
# The bounds of test_end_to_end (its asymmetric 9 x 6 board of the same squares, 6 poses). Measured on seed 1: 0.21
# deg, 0.14 mm; seeds 1-6: 0.03-0.22 deg, 0.02-0.54 mm (a 9 x 6 board in the same sessions: 0.05-0.23 deg,
# 0.03-0.27 mm; handeye_from_bag --images on the bags gives the same results).
MAX_ROTATION_DEG = 0.4
MAX_TRANSLATION_MM = 0.5


def inv(T):
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out


def half_turn_away(a, b):
    """a and b are a half turn apart (the two readings) rather than close (one reading)."""
    rot, _ = pose_error(a, b)
    return rot > 90.0


class Symmetric(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_symmetric')
        cls.seed = int(rospy.get_param('~seed', DEFAULT_SEED))
        cls.dir = tempfile.mkdtemp(prefix='handeye_symmetric_')
        board = os.path.join(cls.dir, 'chessboard_8x6_2.5mm.yaml')
        with open(board, 'w') as f:
            f.write(BOARD)
        cls.bag, cls.truth = simulate_session(cls.dir,
                                              ['--poses', POSES, '--seed', cls.seed, '--target', board] + SESSION)
        sim = cls.truth['simulation']
        topics = sim['topics']
        cls.samples_file = os.path.join(cls.dir, 'node', 'samples.yaml')
        cls.result_file = os.path.join(cls.dir, 'node', 'result.yaml')
        cls.launch = LaunchProcess('demo.launch', {
            'target_file': board, 'samples_file': cls.samples_file, 'result_file': cls.result_file,
            'left_image': topics['camera.left_image_topic'], 'right_image': topics['camera.right_image_topic'],
            'left_camera_info': topics['camera.left_info_topic'],
            'right_camera_info': topics['camera.right_info_topic'], 'output': 'log'}, cls.dir, 'demo')
        rospy.wait_for_service('/compute_handeye', timeout=60)
        rospy.wait_for_message('/target_detector/status', TargetDetectorStatus, timeout=60)
        cls.status = StatusWatcher('/handeye_calibrator/status')
        play_bag(cls.bag)
        wait_until_settled(cls.status, 60)
        cls.response, cls.final = compute_and_status(cls.status, stereo='on')
        cls.samples = load_yaml(cls.samples_file)['samples']
        cls.result = load_yaml(cls.result_file) if os.path.exists(cls.result_file) else {}

    @classmethod
    def tearDownClass(cls):
        if hasattr(cls, 'launch'):
            cls.launch.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def true_camera_T_target(self, sample, right=False):
        """The true pose of the target in the (left or right) camera at the sample's pause."""
        pause = next(p for p in self.truth['simulation']['pauses'] if p['start'] - 0.1 <= sample['stamp'] <= p['end']
                     + 0.1)
        camera = 'transform_right' if right else 'transform'
        return inv(from_yaml(pause['robot']) @ from_yaml(self.truth[camera])) @ from_yaml(self.truth['target']['pose'])

    def other_readings(self, right=False):
        """The samples the detector read the other way from the true target frame (by the truth)."""
        key = 'camera_right' if right else 'camera'
        return [i for i, s in enumerate(self.samples)
                if half_turn_away(from_yaml(s[key]), self.true_camera_T_target(s, right))]

    def test_01_every_sample_is_marked_symmetric(self):
        self.assertGreaterEqual(self.final.samples, MIN_SAMPLES, self.launch.output())
        self.assertLessEqual(self.final.samples, POSES)
        self.assertEqual(len(self.samples), self.final.samples)
        for i, s in enumerate(self.samples):
            self.assertIn('symmetric', s, 'sample %d' % i)
            # The half turn about the board's centre normal, in the target frame (origin at the first corner).
            turn = from_yaml(s['symmetric'])
            self.assertAlmostEqual(abs(turn[2, 2]), 1.0, places=9)
            self.assertAlmostEqual(turn[0, 0], -1.0, places=9)
            np.testing.assert_allclose(turn[:3, 3], [7 * 0.0025, 5 * 0.0025, 0.0], atol=1e-12)
            # Each reading as detected is either the true target frame or the true frame turned, within noise.
            for right in (False, True):
                C = from_yaml(s['camera_right' if right else 'camera'])
                truth = self.true_camera_T_target(s, right)
                rot, trans = min(pose_error(C, truth), pose_error(C @ turn, truth))
                self.assertLess(rot, 1.0, 'sample %d right %s' % (i, right))
                self.assertLess(trans, 1.0, 'sample %d right %s' % (i, right))

    def test_02_both_readings_come_from_the_detector(self):
        # The roll over the whole turn gives both readings, else the test tests nothing.
        other = self.other_readings()
        print('symmetric seed %d: the detector read samples %s of %d the other way (left camera); the calibrator '
              'turned %s (right: %s)'
              % (self.seed, other, len(self.samples), list(self.response.turned), list(self.response.turned_right)))
        self.assertGreater(len(other), 0)
        self.assertLess(len(other), len(self.samples))

    def test_03_the_turned_samples_are_those_read_the_other_way(self):
        r = self.response
        self.assertTrue(r.success, r.message)
        n = len(self.samples)
        self.assertEqual(r.symmetric_samples, n)
        self.assertIn('symmetric target: %d of %d samples' % (n, n), r.message)
        self.assertEqual(list(r.fits_neither), [])
        # With every sample marked, the target frame is the one most samples were read in: the true frame or the
        # true one turned (no image tells them apart; the hand-eye transform is the same); either on a tie.
        other = self.other_readings()
        rest = [i for i in range(n) if i not in other]
        frames = {1: [rest], -1: [other], 0: [other, rest]}[(2 * len(other) > n) - (2 * len(other) < n)]
        self.assertIn(list(r.turned), frames)
        expected = list(r.turned)
        # The right readings: each sample's right one follows its left one, either turned with it or turned alone
        # (turned_right) first.
        other_right = self.other_readings(right=True)
        for i in range(n):
            right_as_left = (i in other_right) != (i in r.turned_right)
            self.assertEqual(right_as_left, i in other, 'sample %d' % i)
        # The result file reports the same.
        sym = self.result['symmetric']
        self.assertEqual(sym['samples'], n)
        self.assertEqual(sym['turned'], expected)
        self.assertEqual(sym['turned_right'], list(r.turned_right))
        self.assertGreater(sym['margin_units'], 10.0)

    def test_04_every_sample_ends_in_one_target_frame(self):
        # After the turns, every sample's implied target pose (Eq. 30 backwards) is the result's target pose.
        X = from_yaml(self.result['transform'])
        anchor_T_target = from_yaml(self.result['target']['pose'])
        turned = set(self.response.turned)
        for i, s in enumerate(self.samples):
            C = from_yaml(s['camera'])
            if i in turned:
                C = C @ from_yaml(s['symmetric'])
            rot, trans = pose_error(from_yaml(s['robot']) @ X @ C, anchor_T_target)
            self.assertLess(rot, 1.0, 'sample %d' % i)
            self.assertLess(trans, 1.0, 'sample %d' % i)
        # That frame is the true target's, or the true one turned.
        truth = from_yaml(self.truth['target']['pose'])
        turn = from_yaml(self.samples[0]['symmetric'])
        rot, trans = min(pose_error(anchor_T_target, truth), pose_error(anchor_T_target @ turn, truth))
        self.assertLess(rot, 1.0)
        self.assertLess(trans, 1.0)

    def test_05_result_against_the_ground_truth(self):
        r = self.response
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.samples_used, len(self.samples))
        rot, trans = pose_error(from_msg(r.transform.transform), from_yaml(self.truth['transform']))
        print('symmetric board seed %d: live result vs ground truth %.4f deg, %.4f mm (%d samples)'
              % (self.seed, rot, trans, r.samples_used))
        self.assertLess(rot, MAX_ROTATION_DEG)
        self.assertLess(trans, MAX_TRANSLATION_MM)
        self.assertTrue(r.stereo)
        rot, trans = pose_error(from_msg(r.transform_right.transform), from_yaml(self.truth['transform_right']))
        self.assertLess(rot, MAX_ROTATION_DEG)
        self.assertLess(trans, MAX_TRANSLATION_MM)


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'symmetric', Symmetric)
