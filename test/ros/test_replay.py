#!/usr/bin/python3
"""The whole pipeline on a synthetic session: a bag written by make_test_bag (TF at 200 Hz with the robot
pausing at 12 poses, camera poses at 20 Hz with 40 ms latency, one NaN, one non-unit quaternion, one stale,
one future-stamped and one outlier message, a 0.3 s TF gap, and a glitch: the first still observation of a pause
10 mm off) is played with its clock into the node in auto mode; each pause must give one sample, the average of
its still observations without the glitch; /compute_handeye must give the true transform, publish it as a static
TF, write a result file that reads back the same, and agree with handeye_from_bag on the same bag."""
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
import tf2_ros

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import (NodeProcess, StatusWatcher, compute_and_status, find_exe, from_msg,  # noqa
                                from_yaml, load_yaml, package_dir, run, wait_for)
from handeye_test_utils import pose_error as error  # noqa

from handeye_ata.srv import ListSamples  # noqa: E402

REASONS = ['not_finite', 'non_unit_quaternion', 'stale', 'extrapolation', 'gap_too_large', 'moving', 'no_right_match',
           'wrong_frame', 'future', 'stereo_inconsistent', 'inconsistent', 'short_pause']


class Replay(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_replay')
        cls.dir = tempfile.mkdtemp(prefix='handeye_replay_')
        cls.bag = os.path.join(cls.dir, 'session.bag')
        cls.truth = os.path.join(cls.dir, 'truth.yaml')
        cls.expect_path = os.path.join(cls.dir, 'expect.yaml')
        code, out = run([find_exe('make_test_bag'), '--out', cls.bag, '--truth', cls.truth, '--expect',
                         cls.expect_path, '--bad', '--poses', '12', '--seed', '11'])
        assert code == 0, out
        cls.expect = load_yaml(cls.expect_path)
        cls.params_file = os.path.join(package_dir(), 'test', 'ros', 'replay_params.yaml')
        params = load_yaml(cls.params_file)
        params['samples_file'] = os.path.join(cls.dir, 'node', 'samples.yaml')
        params['result_file'] = os.path.join(cls.dir, 'node', 'result.yaml')
        params['solver_config'] = os.path.join(package_dir(), 'config', 'calibration.yaml')
        cls.params = params
        cls.node = NodeProcess('handeye_calibrator', 'handeye_calibrator', params, cls.dir)
        rospy.wait_for_service('/compute_handeye', timeout=30)
        cls.status = StatusWatcher('/handeye_calibrator/status')
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)

        # Real rosbag play with its clock (the node runs on use_sim_time), at twice the recorded speed.
        play = subprocess.run(['rosbag', 'play', '--clock', '-d', '1', '--wait-for-subscribers', '-r', '2', '-q',
                               cls.bag], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120)
        assert play.returncode == 0, play.stdout.decode()
        cls.before = cls.status.wait(lambda s: s.observations == cls.expect['observations'] and s.pending == 0, 20,
                                     'the node to receive and decide every camera observation')
        # The last pause ends with the compute request, as the bag's end ends it in handeye_from_bag.
        cls.response, cls.final = compute_and_status(cls.status)

    @classmethod
    def tearDownClass(cls):
        cls.node.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_01_samples_one_per_pause_and_rejections_counted(self):
        # Every pause but the last one ended by the stamps during the bag, the last one with the compute request.
        self.assertEqual(self.before.samples, self.expect['poses'] - 1, self.node.output())
        self.assertEqual(self.before.pause_observations, self.final.last_pause_observations)
        s = self.final
        self.assertEqual(s.samples, self.expect['poses'], self.node.output())
        self.assertEqual(s.pauses_refused, 0)
        self.assertEqual(s.rejected_not_finite, self.expect['not_finite'])
        self.assertEqual(s.rejected_non_unit_quaternion, self.expect['non_unit_quaternion'])
        self.assertEqual(s.rejected_stale, self.expect['stale'])
        self.assertEqual(s.rejected_future, self.expect['future'])  # 30 s ahead of the bag's clock
        self.assertEqual(s.rejected_extrapolation, 0)
        self.assertGreaterEqual(s.rejected_gap_too_large, 1)  # the camera observations during the TF gap
        self.assertGreater(s.rejected_moving, 10 * self.expect['outlier_while_moving'])
        self.assertEqual(s.rejected_no_right_match, 0)
        self.assertEqual(s.rejected_inconsistent, self.expect['inconsistent'])  # the glitch, and only it
        self.assertEqual(s.rejected_short_pause, 0)
        self.assertEqual(s.rejected_stereo_inconsistent, 0)
        self.assertGreater(s.axis_spread_deg, 10.0)
        self.assertGreaterEqual(s.last_skew_s, 0.0)
        self.assertLessEqual(s.last_skew_s, 0.0025 + 1e-9)  # half the 5 ms TF period

    def test_02_result_matches_the_truth(self):
        r = self.response
        self.assertTrue(r.success, r.message)
        truth = load_yaml(self.truth)
        self.assertEqual(r.transform.header.frame_id, truth['parent_frame'])
        self.assertEqual(r.transform.child_frame_id, truth['child_frame'])
        rot, trans = error(from_msg(r.transform.transform), from_yaml(truth['transform']))
        print('result vs truth: %.4f deg, %.4f mm (camera noise 0.05 deg / 0.2 mm, %d samples); residual RMS '
              '%.4f deg, %.4f mm' % (rot, trans, r.samples_used, r.residual_rotation_deg, r.residual_translation_mm))
        self.assertLess(rot, 0.1)
        self.assertLess(trans, 1.0)
        self.assertEqual(r.samples_used, self.expect['poses'])
        self.assertTrue(r.has_uncertainty)
        self.assertEqual(r.result_file, self.params['result_file'])

    def test_03_static_tf_is_in_the_tree(self):
        r = self.response
        parent, child = r.transform.header.frame_id, r.transform.child_frame_id
        wait_for(lambda: self.tf_buffer.can_transform(parent, child, rospy.Time(0)), 10, 'the static TF')
        t = self.tf_buffer.lookup_transform(parent, child, rospy.Time(0))
        rot, trans = error(from_msg(t.transform), from_msg(r.transform.transform))
        self.assertLess(rot, 1e-6)
        self.assertLess(trans, 1e-6)

    def test_04_yaml_round_trip(self):
        r = self.response
        result = load_yaml(self.params['result_file'])
        self.assertEqual(result['format'], 'handeye_ata/result-1')
        self.assertEqual(result['parent_frame'], r.transform.header.frame_id)
        self.assertEqual(result['child_frame'], r.transform.child_frame_id)
        rot, trans = error(from_yaml(result['transform']), from_msg(r.transform.transform))
        self.assertLess(rot, 1e-7)
        self.assertLess(trans, 1e-7)
        samples = load_yaml(self.params['samples_file'])
        self.assertEqual(len(samples['samples']), self.final.samples)
        listed = rospy.ServiceProxy('/handeye_calibrator/list_samples', ListSamples)()
        self.assertEqual(len(listed.samples), len(samples['samples']))
        for info, s in zip(listed.samples, samples['samples']):
            self.assertEqual(info.stamp, s['stamp'])
            rot, trans = error(from_msg(info.robot), from_yaml(s['robot']))
            self.assertLess(trans, 1e-9)
        # The samples file alone reproduces the node's answer offline.
        out = os.path.join(self.dir, 'offline_result.yaml')
        code, text = run([find_exe('handeye_calibrate'), '--samples', self.params['samples_file'], '--config',
                          self.params['solver_config'], '--output', out])
        self.assertEqual(code, 0, text)
        rot, trans = error(from_yaml(load_yaml(out)['transform']), from_msg(r.transform.transform))
        self.assertLess(rot, 1e-7)
        self.assertLess(trans, 1e-7)

    def test_05_handeye_from_bag_agrees_with_the_live_node(self):
        samples_out = os.path.join(self.dir, 'bag_samples.yaml')
        result_out = os.path.join(self.dir, 'bag_result.yaml')
        code, text = run([find_exe('handeye_from_bag'), self.bag, '--params', self.params_file, '--set',
                          'solver_config=' + self.params['solver_config'], '--samples-out', samples_out,
                          '--result-out', result_out])
        self.assertEqual(code, 0, text)
        print(text)
        live = load_yaml(self.params['samples_file'])['samples']
        offline = load_yaml(samples_out)['samples']
        self.assertEqual([s['stamp'] for s in offline], [s['stamp'] for s in live])
        for i, (a, b) in enumerate(zip(offline, live)):
            for key in ('robot', 'camera'):
                rot, trans = error(from_yaml(a[key]), from_yaml(b[key]))
                self.assertLess(rot, 1e-9, 'sample %d %s: %s vs %s' % (i, key, a[key], b[key]))
                self.assertLess(trans, 1e-9, 'sample %d %s' % (i, key))
        rot, trans = error(from_yaml(load_yaml(result_out)['transform']), from_msg(self.response.transform.transform))
        self.assertLess(rot, 1e-7)
        self.assertLess(trans, 1e-7)
        # The same counts, reason by reason.
        counts = dict(re.findall(r'(\w+) (\d+)', re.search(r'rejected:([^;]*);', text).group(1)))
        for reason in REASONS:
            self.assertEqual(int(counts[reason]), getattr(self.final, 'rejected_' + reason), reason)

    def test_06_each_sample_averages_its_pause(self):
        # 20 Hz camera, 1 s pauses: about 16 still observations each; their scatter is the camera noise the bag
        # has (0.05 deg and 0.2 mm per axis: RMS over the three axes 0.087 deg, 0.35 mm).
        samples = load_yaml(self.params['samples_file'])['samples']
        counts = [s['observations'] for s in samples]
        print('observations averaged per sample: %s' % counts)
        # Pause 6 loses the observations whose stillness window reaches into its 0.3 s TF gap.
        start = self.expect['start_s']
        gap_pause = [i for i, s in enumerate(samples) if round((s['stamp'] - start - 0.5) / 1.5) == 6]
        self.assertEqual(len(gap_pause), 1)
        for i, n in enumerate(counts):
            self.assertGreaterEqual(n, 4 if i in gap_pause else 10, 'sample %d: %s' % (i, counts))
        self.assertLessEqual(max(counts), 19)
        glitch_s = self.expect['start_s'] + 8 * 1.5 + 0.5
        glitched = [i for i, s in enumerate(samples) if abs(s['stamp'] - glitch_s) < 0.5]
        self.assertEqual(len(glitched), 1)
        for i, s in enumerate(samples):
            c = s['camera_scatter']
            rot = math.degrees(math.sqrt(c[0] + c[7] + c[14]))
            trans = 1000.0 * math.sqrt(c[21] + c[28] + c[35])
            self.assertGreater(rot, 0.5 * 0.087, 'sample %d' % i)
            self.assertLess(rot, 2.0 * 0.087, 'sample %d' % i)
            self.assertGreater(trans, 0.5 * 0.35, 'sample %d' % i)
            self.assertLess(trans, 2.0 * 0.35, 'sample %d: the glitch (10 mm) would show here' % i)
        # The robot poses were interpolated at the camera stamps: the last pair's skew is at most half the TF period.
        self.assertLessEqual(self.final.last_skew_s, 0.0025 + 1e-9)
        self.assertEqual(self.final.last_pause_observations, counts[-1])


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'replay', Replay)
