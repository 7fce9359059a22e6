#!/usr/bin/python3
"""A real dVRK's video rate on a busy computer: a simulated session as a dVRK 2.2 publishes it (simulate_bag --profile
dvrk_real) with its stereo images streamed at 30 Hz throughout (every pause and every move, 640 x 480 per eye), played
at 1x through launch/dvrk_ecm.launch with its defaults while one busy-loop process per core runs. The detector must keep
up by detecting the newest pair whenever it is free and dropping the older ones (target_detector's ~status dropped):
every pause gives its sample, no observation reaches the calibrator late enough to be rejected as stale (max_age_s of
the calibrator's parameter files), and the detections' latency stays far below it."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import (LaunchProcess, StatusWatcher, compute_and_status, play_bag,  # noqa: E402
                                simulate_session, wait_until_settled)

from handeye_ata.msg import TargetDetectorStatus  # noqa: E402

POSES = 4
RATE_HZ = 30.0
# A pause of 1.5 s and a move of 1.2 s, both filled at 30 Hz: 45 pairs centred in each pause (1.47 s), 35 spread over
# each move (one every 33 ms).
STREAM = ['--set', 'camera.rate_hz=%g' % RATE_HZ, '--set', 'session.pause_s=1.5', '--set', 'session.move_s=1.2',
          '--set', 'camera.images_per_pause=45', '--set', 'camera.images_per_move=35']
DEFAULT_SEED = 3


def max_age_s():
    """The calibrator's lateness bound as dvrk_ecm.launch set it (its parameter files' max_age_s)."""
    return float(rospy.get_param('/handeye_calibrator/max_age_s'))


class DvrkStream(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_dvrk_stream')
        cls.seed = int(rospy.get_param('~seed', DEFAULT_SEED))
        cls.dir = tempfile.mkdtemp(prefix='handeye_dvrk_stream_')
        cls.bag, cls.truth = simulate_session(cls.dir, ['--profile', 'dvrk_real', '--poses', POSES,
                                                        '--seed', cls.seed] + STREAM, timeout=900)
        cls.launch = LaunchProcess('dvrk_ecm.launch', {
            'use_sim_time': 'true', 'samples_file': os.path.join(cls.dir, 'node', 'samples.yaml'),
            'result_file': os.path.join(cls.dir, 'node', 'result.yaml'), 'output': 'log'}, cls.dir, 'dvrk_ecm')
        rospy.wait_for_service('/compute_handeye', timeout=60)
        rospy.wait_for_message('/target_detector/status', TargetDetectorStatus, timeout=60)
        cls.status = StatusWatcher('/handeye_calibrator/status')
        cls.status.wait(lambda s: True, 20, 'a status message')
        # One busy loop per core, at the nodes' priority, for as long as the bag plays.
        cls.busy = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(os.cpu_count() or 1)]
        try:
            play_bag(cls.bag, 1.0)
            wait_until_settled(cls.status, 120)
        finally:
            for p in cls.busy:
                p.kill()
                p.wait()
        # The last pause ends with the compute request (as the bag's end ends it offline).
        cls.response, cls.final = compute_and_status(cls.status)
        cls.detector = rospy.wait_for_message('/target_detector/status', TargetDetectorStatus, timeout=10)
        print('dvrk_stream seed %d: %d pairs received, %d detected, %d dropped, %d unpaired; latency at most %.3f s; '
              'calibrator: %d observations, %d samples, %d stale, %d moving'
              % (cls.seed, cls.detector.images_received, cls.detector.images_received - cls.detector.dropped,
                 cls.detector.dropped, cls.detector.unpaired, cls.detector.max_latency_s, cls.final.observations,
                 cls.final.samples, cls.final.rejected_stale, cls.final.rejected_moving))

    @classmethod
    def tearDownClass(cls):
        if hasattr(cls, 'launch'):
            cls.launch.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_01_one_sample_per_pause(self):
        self.assertEqual(self.final.samples, POSES, '%s\n%s' % (self.final, self.detector))

    def test_02_no_observation_is_stale(self):
        self.assertEqual(self.final.rejected_stale, 0, self.final)

    def test_03_the_detector_kept_up_with_the_stream(self):
        d = self.detector
        pairs = self.truth['simulation']['images']
        # Every pair reached the detector and was paired; what it could not detect in time it dropped, never queued:
        # its results came well within the calibrator's max_age_s of their images.
        self.assertEqual(d.images_received, pairs, d)
        self.assertEqual(d.unpaired, 0, d)
        self.assertGreater(d.images_received - d.dropped, 0, d)
        self.assertLess(d.max_latency_s, 0.5 * max_age_s(), d)


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'dvrk_stream', DvrkStream)
