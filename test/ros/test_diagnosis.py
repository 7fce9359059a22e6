#!/usr/bin/python3
"""A setup mistake under a real master: a session whose robot poses were given the wrong way round (effector_T_base,
as a TF lookup in the wrong direction gives them). /compute_handeye answers success: false naming the mistake and its
fix (message and `diagnosis`), publishes no static TF and writes no result file; ~status says so; force: true
publishes and writes it anyway (the file marked); the same samples the right way round calibrate as usual and clear
the diagnosis."""
import os
import shutil
import sys
import tempfile
import unittest

import rospy
import rostest
import tf2_ros
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import NodeProcess, StatusWatcher, find_exe, from_msg, load_yaml, run, wait_for  # noqa: E402

from handeye_ata.srv import ComputeHandEye, FileOperation  # noqa: E402
from handeye_ata.transforms import inv, matrix_quaternion, pose_error, pose_matrix  # noqa: E402

NODE = 'diagnosis_calibrator'


def invert_robot_poses(path, out):
    """The samples file with every robot pose inverted."""
    doc = load_yaml(path)
    for s in doc['samples']:
        r = s['robot']
        T = inv(pose_matrix(r['translation'], r['rotation']))
        s['robot'] = {'translation': [float(v) for v in T[:3, 3]],
                      'rotation': [float(v) for v in matrix_quaternion(T[:3, :3])]}
    with open(out, 'w') as f:
        yaml.safe_dump(doc, f, default_flow_style=None)


class Diagnosis(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_diagnosis')
        cls.dir = tempfile.mkdtemp(prefix='handeye_diagnosis_')
        cls.right = os.path.join(cls.dir, 'right.yaml')
        cls.truth = os.path.join(cls.dir, 'truth.yaml')
        code, out = run([find_exe('handeye_synth'), '--out', cls.right, '--truth', cls.truth, '--poses', '12',
                         '--motion-rotation-deg', '25', '--motion-translation-mm', '100', '--robot-noise-deg', '0.1',
                         '--robot-noise-mm', '0.5', '--camera-noise-deg', '0.1', '--camera-noise-mm', '0.5',
                         '--seed', '4'])
        assert code == 0, out
        cls.samples = os.path.join(cls.dir, 'samples.yaml')  # handeye_synth's frames: base, effector, camera_left
        invert_robot_poses(cls.right, cls.samples)
        cls.result_file = os.path.join(cls.dir, 'result.yaml')
        cls.node = NodeProcess('handeye_calibrator', NODE, {
            'samples_file': cls.samples, 'resume': True, 'result_file': cls.result_file,
            'robot_base_frame': 'base', 'robot_effector_frame': 'effector', 'camera_frame': 'camera_left',
            'compute_service': '~compute_handeye', 'status_rate_hz': 10.0}, cls.dir)
        cls.compute = '/%s/compute_handeye' % NODE
        rospy.wait_for_service(cls.compute, timeout=60)
        cls.status = StatusWatcher('/%s/status' % NODE)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)

    @classmethod
    def tearDownClass(cls):
        cls.node.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def published(self, timeout):
        try:
            return self.tf_buffer.lookup_transform('effector', 'camera_left', rospy.Time(0), rospy.Duration(timeout))
        except tf2_ros.TransformException:
            return None

    def test_refuses_then_forced_then_right(self):
        self.status.wait(lambda s: s.samples == 12, 30, 'the 12 resumed samples')
        res = rospy.ServiceProxy(self.compute, ComputeHandEye)()
        self.assertFalse(res.success, res.message)
        self.assertIn('the samples contradict the setup', res.message)
        self.assertIn('robot_pose_inverted', res.message)
        self.assertIn('setup_swapped', res.message)
        self.assertIn('Fix: ', res.message)
        self.assertIn('force: true', res.message)
        self.assertEqual(len(res.diagnosis), 1)
        d = res.diagnosis[0]
        self.assertIn(d.cause, ('robot_pose_inverted', 'setup_swapped', 'camera_pose_inverted'))
        self.assertIn('setup_swapped', [d.cause] + list(d.same_as))
        self.assertTrue(any('eye_on_base' in f for f in d.fix), d.fix)
        self.assertTrue(d.figures and len(d.given) == len(d.figures) == len(d.reread))
        k = list(d.figures).index('validation_translation_mm')
        self.assertGreater(d.given[k], 10 * d.reread[k])
        self.assertEqual(res.result_file, '')
        self.assertFalse(os.path.exists(self.result_file))
        self.assertIsNone(self.published(2.0), 'a static TF was published for a contradicted result')
        s = self.status.wait(lambda s: s.diagnosis, 10, 'the diagnosis in ~status')
        self.assertIn('robot_pose_inverted', s.diagnosis[0])
        # The log says why too.
        wait_for(lambda: 'the samples contradict the setup' in self.node.output(), 10, 'the error in the log')

        # Forced: published and written, the file marked.
        res = rospy.ServiceProxy(self.compute, ComputeHandEye)(force=True)
        self.assertTrue(res.success, res.message)
        self.assertIn('published as forced', res.message)
        self.assertEqual(len(res.diagnosis), 1)
        self.assertTrue(os.path.exists(self.result_file))
        self.assertTrue(load_yaml(self.result_file)['diagnosis'])
        self.assertIsNotNone(self.published(10.0))

        # The same samples the right way round: calibrated, the diagnosis gone.
        load = rospy.ServiceProxy('/%s/load_samples' % NODE, FileOperation)(self.right)
        self.assertTrue(load.success, load.message)
        res = rospy.ServiceProxy(self.compute, ComputeHandEye)()
        self.assertTrue(res.success, res.message)
        self.assertEqual(len(res.diagnosis), 0)
        self.assertNotIn('diagnosis', load_yaml(self.result_file))
        truth = load_yaml(self.truth)['transform']
        rot_deg, trans_mm = pose_error(from_msg(res.transform.transform),
                                       pose_matrix(truth['translation'], truth['rotation']))
        self.assertLess(rot_deg, 1.0)
        self.assertLess(trans_mm, 10.0)
        self.status.wait(lambda s: not s.diagnosis, 10, 'the diagnosis cleared in ~status')


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'diagnosis', Diagnosis)
