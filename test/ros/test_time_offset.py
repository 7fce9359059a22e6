#!/usr/bin/python3
"""The camera-robot time offset in the node: a synthetic session that barely pauses (make_test_bag, TF at 200 Hz,
camera poses at 30 Hz stamped 60 ms late) is played into the node with estimate_time_offset and time_offset_s: auto
and samples taken while moving (still_window_s 0). /compute_handeye must report the estimate in its answer and in the
result file; a node started again with auto must read that estimate, pair the same session at it, and calibrate
closer to the truth than the first session's samples paired without it."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import (NodeProcess, StatusWatcher, find_exe, from_msg, from_yaml, load_yaml,  # noqa
                                package_dir, run)
from handeye_test_utils import pose_error as error  # noqa

from handeye_ata.srv import ComputeHandEye  # noqa: E402

OFFSET_S = 0.06


class TimeOffset(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_time_offset')
        cls.dir = tempfile.mkdtemp(prefix='handeye_time_offset_')
        cls.bag = os.path.join(cls.dir, 'session.bag')
        cls.truth = os.path.join(cls.dir, 'truth.yaml')
        cls.expect_path = os.path.join(cls.dir, 'expect.yaml')
        code, out = run([find_exe('make_test_bag'), '--out', cls.bag, '--truth', cls.truth, '--expect',
                         cls.expect_path, '--poses', '10', '--pause', '0.1', '--move', '1.2', '--camera-rate', '30',
                         '--stamp-offset', str(OFFSET_S), '--seed', '4'])
        assert code == 0, out
        cls.expect = load_yaml(cls.expect_path)
        params = load_yaml(os.path.join(package_dir(), 'test', 'ros', 'replay_params.yaml'))
        params.update({'solver_config': os.path.join(package_dir(), 'config', 'calibration.yaml'),
                       'still_window_s': 0.0, 'pause_max_observations': 1, 'pause_min_observations': 1,
                       'time_offset_s': 'auto',
                       'estimate_time_offset': True,
                       'samples_file': os.path.join(cls.dir, 'first', 'samples.yaml'),
                       'result_file': os.path.join(cls.dir, 'first', 'result.yaml')})
        cls.params = params
        cls.first, cls.first_log, cls.first_status = cls.session(params, estimated=True)
        second = dict(params, estimate_time_offset=False, time_offset_file=params['result_file'],
                      samples_file=os.path.join(cls.dir, 'second', 'samples.yaml'),
                      result_file=os.path.join(cls.dir, 'second', 'result.yaml'))
        cls.second_params = second
        cls.second, cls.second_log, cls.second_status = cls.session(second)

    @classmethod
    def session(cls, params, estimated=False):
        """Starts the node, plays the bag into it, calls /compute_handeye; returns the answer, the node's log and its
        ~status before the call and after it (after: once it names an estimate, when `estimated`), with what
        `handeye_client status` printed then."""
        node = NodeProcess('handeye_calibrator', 'handeye_calibrator', params, cls.dir)
        try:
            rospy.wait_for_service('/compute_handeye', timeout=30)
            status = StatusWatcher('/handeye_calibrator/status')
            play = subprocess.run(['rosbag', 'play', '--clock', '-d', '1', '--wait-for-subscribers', '-r', '2', '-q',
                                   cls.bag], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120)
            assert play.returncode == 0, play.stdout.decode()
            before = status.wait(lambda s: s.observations == cls.expect['observations'] and s.pending == 0, 20,
                                 'the node to receive every camera observation')
            answer = rospy.ServiceProxy('/compute_handeye', ComputeHandEye)()
            after = status.wait(lambda s: s.time_offset_source.startswith('estimated') or not estimated, 20,
                                'the status to name the estimate')
            status.sub.unregister()
            code, client = run([find_exe('handeye_client'), '--node', '/handeye_calibrator', 'status'])
            assert code == 0, client
            return answer, node.output(), (before, after, client)
        finally:
            node.kill()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_01_the_estimate_is_reported_in_the_answer_and_the_result_file(self):
        r = self.first
        self.assertTrue(r.success, r.message + self.first_log)
        self.assertIn('time offset', r.message)
        self.assertIn('no estimate yet', self.first_log)  # auto before any estimate: 0
        block = load_yaml(self.params['result_file'])['time_offset']
        self.assertEqual(block['applied_ms'], 0.0)
        e = block['estimate']
        print('node estimate: %.2f ms +- %.2f ms (true %.0f ms); correlation %.2f ms'
              % (e['offset_ms'], e['sigma_ms'], OFFSET_S * 1e3, e['correlation']['offset_ms']))
        self.assertAlmostEqual(e['offset_ms'], OFFSET_S * 1e3, delta=2.0)
        self.assertLess(e['sigma_ms'], 1.0)
        self.assertEqual(e['method'], 'correlation + pose refinement profile')
        # ~status: 0 from the auto note before the estimate, the estimate applied after it.
        before, after, client = self.first_status
        self.assertEqual(before.time_offset_s, 0.0)
        self.assertIn('no estimate yet', before.time_offset_source)
        self.assertAlmostEqual(after.time_offset_s * 1e3, e['offset_ms'], places=6)
        self.assertIn('estimated by /compute_handeye: %.2f ms' % e['offset_ms'], after.time_offset_source)
        self.assertIn('time offset %.2f ms (estimated by /compute_handeye' % e['offset_ms'], client)

    def test_02_a_node_started_with_auto_pairs_at_the_estimate(self):
        estimate_ms = load_yaml(self.params['result_file'])['time_offset']['estimate']['offset_ms']
        self.assertIn('time_offset_s auto: %.2f ms' % estimate_ms, self.second_log)
        before, _, _ = self.second_status
        self.assertAlmostEqual(before.time_offset_s * 1e3, estimate_ms, places=6)
        self.assertIn('the estimate in ' + self.params['result_file'], before.time_offset_source)
        r = self.second
        self.assertTrue(r.success, r.message + self.second_log)
        self.assertAlmostEqual(load_yaml(self.second_params['result_file'])['time_offset']['applied_ms'],
                               estimate_ms, places=6)
        # The samples' stamps are on the robot's clock: the camera stamps (13 ms + k / 30 s after the start, plus the
        # offset) minus the estimate; a sample of one observation has its stamp (one of several, their mean).
        start, rate = self.expect['start_s'], 30.0
        samples = load_yaml(self.second_params['samples_file'])['samples']
        singles = [s for s in samples if s.get('observations', 1) == 1]
        self.assertGreater(len(singles), 10)
        for s in singles:
            camera_stamp = s['stamp'] + estimate_ms / 1e3
            k = round((camera_stamp - OFFSET_S - start - 0.013) * rate)
            self.assertAlmostEqual(camera_stamp, start + 0.013 + k / rate + OFFSET_S, delta=1e-6)

    def test_03_samples_taken_while_moving_need_the_offset(self):
        truth = from_yaml(load_yaml(self.truth)['transform'])
        _, without = error(from_msg(self.first.transform.transform), truth)
        _, with_offset = error(from_msg(self.second.transform.transform), truth)
        used = (self.first.samples_used, self.second.samples_used)
        print('continuous collection, translation error against the truth: %.3f mm paired at 0, %.3f mm at the '
              'estimate (%d and %d samples)' % ((without, with_offset) + used))
        self.assertGreater(self.second.samples_used, 20)
        self.assertLess(with_offset, 1.0)
        self.assertGreater(without, 2.0 * with_offset)


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'time_offset', TimeOffset)
