#!/usr/bin/python3
"""Nothing lost: samples taken with ~take_sample are on disk at once; after SIGKILL, resume:=true brings the
same samples back; a new session keeps the old file as a backup; and killing the node at random moments
while it takes samples quickly always leaves a valid samples file that resumes to the same samples."""
import glob
import math
import os
import random
import shutil
import signal
import sys
import tempfile
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TransformStamped

from handeye_ata.transforms import matrix_quaternion, rot

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import NodeProcess, load_yaml, wait_for  # noqa: E402

from handeye_ata.srv import ListSamples  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

NODE = 'resume_calibrator'


def robot_pose(k):
    """Distinct robot poses: 12 deg steps about changing axes."""
    R = rot([1, k % 3, (k + 1) % 2 + 0.5], math.radians(12.0 * (k + 1)))
    return R, np.array([0.3 + 0.01 * k, 0.02 * (k % 4), 0.2])


class Resume(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_resume')
        cls.dir = tempfile.mkdtemp(prefix='handeye_resume_')
        cls.robot = rospy.Publisher('/resume/robot_pose', TransformStamped, queue_size=20000)
        cls.camera = rospy.Publisher('/resume/target_pose', PoseStamped, queue_size=1000)
        cls.clock = rospy.get_time() + 1.0

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def tearDown(self):
        for node in self.nodes:
            node.kill()

    def setUp(self):
        self.nodes = []

    def start(self, samples_file, mode, resume):
        params = {'robot_source': 'topic', 'robot_pose_topic': '/resume/robot_pose',
                  'target_pose_topic': '/resume/target_pose', 'mode': mode, 'resume': resume,
                  'samples_file': samples_file, 'result_file': os.path.join(self.dir, 'result.yaml'),
                  'take_timeout_s': 5.0, 'status_rate_hz': 20.0,
                  # A sample per observation (its pause ends with it): this test is about the file, not pauses.
                  'pause_max_observations': 1, 'pause_min_observations': 1,
                  'max_future_s': 1000.0}  # the pairs are published faster than real time, stamps ahead of the clock
        for old in self.nodes:
            old.kill()
        node = NodeProcess('handeye_calibrator', NODE, params, self.dir)
        self.nodes.append(node)
        wait_for(lambda: self.robot.get_num_connections() > 0 and self.camera.get_num_connections() > 0, 30,
                 'the node to subscribe')
        rospy.wait_for_service('/%s/list_samples' % NODE, timeout=30)
        return node

    def publish_pair(self, k, tc):
        R, t = robot_pose(k)
        q = matrix_quaternion(R)
        for i in range(121):  # 200 Hz from tc - 0.4 to tc + 0.2
            m = TransformStamped()
            m.header.stamp = rospy.Time.from_sec(tc - 0.4 + i / 200.0)
            m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = t
            m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z, m.transform.rotation.w = q
            self.robot.publish(m)
        c = PoseStamped()
        c.header.stamp = rospy.Time.from_sec(tc)
        c.pose.position.x, c.pose.position.y, c.pose.position.z = 0.01 * k, -0.02, 0.3
        c.pose.orientation.w = 1.0
        self.camera.publish(c)

    def listed(self):
        return rospy.ServiceProxy('/%s/list_samples' % NODE, ListSamples)().samples

    def test_01_sigkill_after_n_samples_then_resume_gives_them_back(self):
        samples_file = os.path.join(self.dir, 'kill', 'samples.yaml')
        node = self.start(samples_file, 'manual', True)
        take = rospy.ServiceProxy('/%s/take_sample' % NODE, Trigger)
        n = 5
        for k in range(n):
            result = {}
            caller = threading.Thread(target=lambda: result.update(r=take()))
            caller.start()
            time.sleep(0.3)  # the request is registered; the pair comes after it
            self.publish_pair(k, rospy.get_time())
            caller.join(10)
            self.assertTrue(result['r'].success, result['r'].message)
            self.assertIn('sample %d taken' % k, result['r'].message)
            self.assertEqual(len(load_yaml(samples_file)['samples']), k + 1)  # on disk at once
        before = load_yaml(samples_file)['samples']
        node.kill(signal.SIGKILL)
        self.assertEqual(node.proc.returncode, -signal.SIGKILL)
        self.assertEqual(load_yaml(samples_file)['samples'], before)

        node = self.start(samples_file, 'manual', True)
        self.assertIn('resumed %d samples' % n, wait_for(lambda: 'resumed' in node.output() and node.output(), 10,
                                                         'the resume message'))
        listed = self.listed()
        self.assertEqual(len(listed), n)
        for info, s, k in zip(listed, before, range(n)):
            self.assertEqual(info.stamp, s['stamp'])
            R, t = robot_pose(k)
            self.assertAlmostEqual(info.robot.translation.x, t[0], places=12)
            self.assertAlmostEqual(info.robot.translation.y, t[1], places=12)
            q = matrix_quaternion(R)
            sign = 1.0 if q[3] >= 0 else -1.0
            self.assertAlmostEqual(info.robot.rotation.x, sign * q[0], places=12)
            self.assertAlmostEqual(info.robot.rotation.w, sign * q[3], places=12)
            self.assertAlmostEqual(info.camera.translation.x, 0.01 * k, places=12)
        node.kill()

        # A new session (resume false) keeps the old samples as a backup and starts empty.
        node = self.start(samples_file, 'manual', False)
        self.assertEqual(len(self.listed()), 0)
        backups = glob.glob(samples_file + '.previous-*')
        self.assertEqual(len(backups), 1, os.listdir(os.path.dirname(samples_file)))
        self.assertEqual(load_yaml(backups[0])['samples'], before)
        node.kill()

    def test_02_killed_at_random_moments_the_file_is_always_valid(self):
        rng = random.Random(3)
        samples_file = os.path.join(self.dir, 'random', 'samples.yaml')
        k = 0
        for attempt in range(3):
            node = self.start(samples_file, 'auto', True)
            resumed = len(self.listed())
            tc = rospy.get_time() + 1.0
            deadline = time.time() + rng.uniform(0.5, 1.5)
            while time.time() < deadline:
                self.publish_pair(k, tc)
                k += 1
                tc += 1.0
            node.kill(signal.SIGKILL)
            data = load_yaml(samples_file)  # valid YAML at whatever moment the kill came
            self.assertEqual(data['format'], 'handeye_ata/samples-1')
            count = len(data['samples'])
            self.assertGreaterEqual(count, resumed)
            node = self.start(samples_file, 'auto', True)
            self.assertEqual(len(self.listed()), count, 'attempt %d' % attempt)
            node.kill()
        self.assertGreater(count, 3)


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'resume', Resume)
