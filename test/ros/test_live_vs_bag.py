#!/usr/bin/python3
"""The live node takes the samples handeye_from_bag takes from the same bag, and no glitch becomes one.

A dVRK-like stereo session is written by the test (dvrk_like_bag.py, its own code, fixed seed: TF ECM_base -> ECM at
400 Hz with encoder jitter that trips the stillness gate now and then, 3 s pauses at 12 poses, both cameras' target
poses at 20 Hz arriving 30 ms late on their own topics, 1 % NaN messages, 1 % left poses 0.5 m off and a wild left
pose as the first still observation of three pauses, the stereo extrinsic in a latched /tf_static). It is played
with `rosbag play --clock` at 1x into the node in auto mode while one busy loop per core loads the machine, then
/compute_handeye ends the last pause. handeye_from_bag reads the same bag with the same parameters. The two must
give the same samples (count, stamps, poses within 1e-9), none of them a glitch (against the truth the generator
wrote), each the average of at least pause_min_observations, in fact of most of its pause."""
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dvrk_like_bag import Session, inverse, node_params  # noqa: E402
from handeye_test_utils import (NodeProcess, StatusWatcher, compute_and_status, find_exe, from_yaml,  # noqa: E402
                                load_yaml, package_dir, play_bag, pose_error, run)

REASONS = ['not_finite', 'non_unit_quaternion', 'stale', 'extrapolation', 'gap_too_large', 'moving', 'no_right_match',
           'wrong_frame', 'future', 'stereo_inconsistent', 'inconsistent', 'short_pause']
SEED = 7
JITTER_DEG = 0.02  # encoder jitter that trips the stillness gate (0.1 deg within 0.2 s) at some still poses
MIN_OBSERVATIONS = 2  # the default of pause_min_observations (config/handeye_calibrator.yaml)


class LiveVsBag(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_live_vs_bag')
        cls.dir = tempfile.mkdtemp(prefix='handeye_live_vs_bag_')
        cls.bag = os.path.join(cls.dir, 'dvrk_like.bag')
        cls.truth = Session(seed=SEED, jitter_deg=JITTER_DEG).write(cls.bag, os.path.join(cls.dir, 'truth.yaml'))
        params = node_params('auto')
        params['solver_config'] = os.path.join(package_dir(), 'config', 'calibration.yaml')
        cls.params_file = os.path.join(cls.dir, 'params.yaml')
        with open(cls.params_file, 'w') as f:
            yaml.safe_dump(params, f)
        params.update({'samples_file': os.path.join(cls.dir, 'node', 'samples.yaml'),
                       'result_file': os.path.join(cls.dir, 'node', 'result.yaml'), 'status_rate_hz': 10.0})
        cls.params = params
        cls.node = NodeProcess('handeye_calibrator', 'handeye_calibrator', params, cls.dir)
        try:
            cls.run_session()
        except BaseException:
            cls.node.kill()  # tearDownClass does not run when setUpClass fails
            raise

    @classmethod
    def run_session(cls):
        """Plays the bag into the node under load, computes, and reads the bag with handeye_from_bag."""
        rospy.wait_for_service('/compute_handeye', timeout=30)
        cls.status = StatusWatcher('/handeye_calibrator/status')
        cls.status.wait(lambda s: True, 20, 'a status message')
        # One busy loop per core: the node, rosbag play and the master share what is left.
        busy = [subprocess.Popen(['/usr/bin/python3', '-c', 'while True: pass']) for _ in range(os.cpu_count() or 1)]
        try:
            play_bag(cls.bag, 1.0)
            cls.before = cls.status.wait(
                lambda s: s.observations == cls.truth['observations']['left'] and s.pending == 0, 30,
                'the node to receive and decide every left observation')
        finally:
            for p in busy:
                p.kill()
                p.wait()
        cls.response, cls.final = compute_and_status(cls.status)
        cls.live = load_yaml(cls.params['samples_file'])
        cls.offline_samples = os.path.join(cls.dir, 'bag_samples.yaml')
        cls.offline_result = os.path.join(cls.dir, 'bag_result.yaml')
        code, cls.offline_text = run([find_exe('handeye_from_bag'), cls.bag, '--params', cls.params_file,
                                      '--samples-out', cls.offline_samples, '--result-out', cls.offline_result])
        assert code == 0, cls.offline_text
        cls.offline = load_yaml(cls.offline_samples)

    @classmethod
    def tearDownClass(cls):
        cls.node.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def pause_of(self, sample):
        """The truth's pause whose still time holds the sample's stamp."""
        for k, p in enumerate(self.truth['pauses']):
            if p['start'] <= sample['stamp'] <= p['end']:
                return k
        return None

    def test_01_live_samples_are_the_bags(self):
        live, offline = self.live['samples'], self.offline['samples']
        self.assertEqual(len(live), len(offline), self.node.output()[-3000:])
        self.assertEqual([s['stamp'] for s in live], [s['stamp'] for s in offline])
        for i, (a, b) in enumerate(zip(live, offline)):
            self.assertEqual(a['observations'], b['observations'], 'sample %d' % i)
            for key in ('robot', 'camera', 'camera_right'):
                rot, trans = pose_error(from_yaml(a[key]), from_yaml(b[key]))
                self.assertLess(rot, 1e-9, 'sample %d %s' % (i, key))
                self.assertLess(trans, 1e-9, 'sample %d %s' % (i, key))
        # The same decisions, reason by reason.
        counts = dict(re.findall(r'(\w+) (\d+)', re.search(r'rejected:([^;]*);', self.offline_text).group(1)))
        for reason in REASONS:
            self.assertEqual(int(counts[reason]), getattr(self.final, 'rejected_' + reason), reason)
        refused = int(re.search(r'(\d+) pauses refused', self.offline_text).group(1))
        self.assertEqual(refused, self.final.pauses_refused)
        # The results agree as the samples do.
        self.assertTrue(self.response.success, self.response.message)
        rot, trans = pose_error(from_yaml(load_yaml(self.offline_result)['transform']),
                                from_yaml(load_yaml(self.params['result_file'])['transform']))
        self.assertLess(rot, 1e-6)
        self.assertLess(trans, 1e-6)

    def test_02_one_sample_per_pause_and_none_is_a_glitch(self):
        samples = self.live['samples']
        pauses = [self.pause_of(s) for s in samples]
        self.assertEqual(pauses, list(range(len(self.truth['pauses']))))
        X = from_yaml(self.truth['hand_eye'])
        base_T_target = from_yaml(self.truth['base_T_target'])
        left_T_right = from_yaml(self.truth['left_T_right'])
        worst = [0.0, 0.0]
        for i, s in enumerate(samples):
            robot = from_yaml(s['robot'])
            rot, trans = pose_error(robot, from_yaml(self.truth['pauses'][pauses[i]]['robot']))
            self.assertLess(rot, 0.02, 'sample %d robot' % i)
            self.assertLess(trans, 0.05, 'sample %d robot' % i)
            left = inverse(X).dot(inverse(robot)).dot(base_T_target)
            for key, truth in (('camera', left), ('camera_right', inverse(left_T_right).dot(left))):
                rot, trans = pose_error(from_yaml(s[key]), truth)
                worst = [max(worst[0], rot), max(worst[1], trans)]
                # A glitch is 500 mm off; the camera noise averaged over a pause is below 0.1 mm.
                self.assertLess(rot, 0.05, 'sample %d %s' % (i, key))
                self.assertLess(trans, 0.3, 'sample %d %s' % (i, key))
        print('samples against the truth: worst camera pose %.4f deg, %.4f mm' % tuple(worst))
        self.assertGreater(self.final.rejected_stereo_inconsistent, 0)  # the wild left poses, by the extrinsic
        self.assertEqual(self.final.rejected_stale, 0)
        self.assertEqual(self.final.stereo_extrinsic_source, 'tf')

    def test_03_each_sample_averages_its_pause(self):
        counts = [s['observations'] for s in self.live['samples']]
        print('observations averaged per sample: %s' % counts)
        # A 3 s pause at 20 Hz has about 55 still observations: less the NaN and wild ones and those the jitter trips.
        for i, n in enumerate(counts):
            self.assertGreaterEqual(n, MIN_OBSERVATIONS, 'sample %d' % i)
            self.assertGreaterEqual(n, 25, 'sample %d: %s' % (i, counts))
        self.assertEqual(self.final.last_pause_observations, counts[-1])
        self.assertEqual(self.final.skipped_close, 0)  # no pause split into parts

    def test_04_result_against_the_truth(self):
        X = from_yaml(self.truth['hand_eye'])
        live = load_yaml(self.params['result_file'])
        rot, trans = pose_error(from_yaml(live['transform']), X)
        print('live result against the truth: %.4f deg, %.4f mm (%d samples)' % (rot, trans, live['samples_used']))
        self.assertLess(rot, 0.1)
        self.assertLess(trans, 0.5)
        self.assertFalse(math.isnan(rot))


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'live_vs_bag', LiveVsBag)
