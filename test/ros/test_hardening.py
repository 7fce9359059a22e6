#!/usr/bin/python3
"""What a hostile session must not break, on the live node:
  1. one TF message stamped far in the future (a clock jump, a bad publisher) is refused and counted, and the
     pairing goes on taking samples; a clock that jumps back (a bag played again, a simulation restarted) clears
     the buffers and the pairing goes on with the new stamps;
  2. a full disk: a sample that cannot be written is not counted as stored, ~take_sample says so, ~status shows
     the write error and the samples kept in memory only, and when space comes back the retry writes them all
     (after SIGKILL and resume they are all there);
  3. ~load_samples on a named pipe, /dev/zero, a directory or a huge file answers at once, in words, and other
     services are answered while a ~take_sample waits."""
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TransformStamped
from rosgraph_msgs.msg import Clock
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import NodeProcess, StatusWatcher, load_yaml, wait_for  # noqa: E402

from handeye_ata.srv import FileOperation, ListSamples  # noqa: E402
from handeye_ata.transforms import matrix_quaternion as quaternion, rot  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402


def robot_pose(k):
    """Distinct robot poses: 12 deg steps about changing axes."""
    R = rot([1, k % 3, (k + 1) % 2 + 0.5], math.radians(12.0 * (k + 1)))
    return R, np.array([0.3 + 0.01 * k, 0.02 * (k % 4), 0.2])


def transform(stamp, R, t, parent='base', child='tool'):
    m = TransformStamped()
    m.header.stamp = rospy.Time.from_sec(stamp)
    m.header.frame_id, m.child_frame_id = parent, child
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = t
    m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z, m.transform.rotation.w = quaternion(R)
    return m


def camera_pose(stamp, k):
    c = PoseStamped()
    c.header.stamp = rospy.Time.from_sec(stamp)
    c.header.frame_id = 'camera'
    c.pose.position.x, c.pose.position.y, c.pose.position.z = 0.01 * k, -0.02, 0.3
    c.pose.orientation.w = 1.0
    return c


class Session(object):
    """A node and the publishers of one test; robot poses on /tf (robot_source: tf) or on a topic."""

    def __init__(self, test, name, params, tf=False):
        self.name = name
        self.tf = tf
        self.last_tc = 0.0
        prefix = '/' + name
        base = {'robot_source': 'tf' if tf else 'topic', 'robot_pose_topic': prefix + '/robot_pose',
                'target_pose_topic': prefix + '/target_pose', 'mode': 'auto', 'status_rate_hz': 20.0,
                'take_timeout_s': 3.0, 'result_file': os.path.join(test.dir, name + '_result.yaml'),
                # A sample per observation (its pause ends with it): these tests are about clocks and disks, not pauses.
                'pause_max_observations': 1, 'pause_min_observations': 1}
        base.update(params)
        self.robot = rospy.Publisher('/tf', TFMessage, queue_size=20000) if tf else \
            rospy.Publisher(prefix + '/robot_pose', TransformStamped, queue_size=20000)
        self.camera = rospy.Publisher(prefix + '/target_pose', PoseStamped, queue_size=1000)
        self.node = NodeProcess('handeye_calibrator', name, base, test.dir)
        wait_for(lambda: self.robot.get_num_connections() > 0 and self.camera.get_num_connections() > 0, 30,
                 'the node to subscribe')
        self.status = StatusWatcher(prefix + '/status')
        self.wait(lambda s: True, 20, 'a status message')

    def wait(self, predicate, timeout, what):
        """StatusWatcher.wait, with the node's last log lines and status in the failure message."""
        try:
            return self.status.wait(predicate, timeout, what)
        except AssertionError as e:
            raise AssertionError('%s\nlast status: %s\nnode log:\n%s' % (
                e, self.status.last, '\n'.join(self.node.output().split('\n')[-25:])))

    def publish_robot(self, stamp, R, t):
        m = transform(stamp, R, t)
        self.robot.publish(TFMessage([m]) if self.tf else m)

    def publish_pair(self, k, tc, rate=200.0):
        """The robot still at pose k from tc - 0.4 to tc + 0.2 and a camera observation at tc."""
        R, t = robot_pose(k)
        for i in range(int(0.6 * rate) + 1):
            self.publish_robot(tc - 0.4 + i / rate, R, t)
        self.camera.publish(camera_pose(tc, k))

    def take_pair(self, k):
        """publish_pair near the clock (wall time; never within a second of the previous pair, whose robot
        poses would still cover it) and wait for the node to hold one more sample in memory."""
        before = self.status.last.samples_in_memory
        self.last_tc = max(self.last_tc + 1.0, rospy.get_time() + 0.5)
        self.publish_pair(k, self.last_tc)
        return self.wait(lambda st: st.samples_in_memory == before + 1, 15, 'sample %d' % k)

    def service(self, name, kind):
        return rospy.ServiceProxy('/%s/%s' % (self.name, name), kind)

    def kill(self, sig=signal.SIGINT):
        self.node.kill(sig)
        self.robot.unregister()
        self.camera.unregister()
        self.status.sub.unregister()


class Hardening(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_hardening')
        cls.dir = tempfile.mkdtemp(prefix='handeye_hardening_')

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_01_a_future_tf_message_is_refused_and_sampling_goes_on(self):
        s = Session(self, 'future_calibrator', {'samples_file': os.path.join(self.dir, 'future', 'samples.yaml')},
                    tf=True)
        try:
            for k in range(2):
                s.take_pair(k)
            R, t = robot_pose(7)
            s.publish_robot(rospy.get_time() + 100000.0, R, t)  # the message of the adversarial run
            s.wait(lambda st: st.robot_poses_future == 1, 10, 'the future TF to be counted')
            for k in range(2, 5):
                s.take_pair(k)
            last = s.wait(lambda st: st.samples == 5, 15, 'samples after the future TF')
            self.assertEqual(last.rejected_stale, 0, last.last_rejection)
            self.assertNotIn('TF_OLD_DATA', s.node.output())
        finally:
            s.kill()

    def test_02_a_clock_jumping_back_clears_the_buffers(self):
        """Simulated time: the test publishes /clock; after a jump back of 1000 s the same robot poses and
        observations at the new stamps give samples again."""
        clock = rospy.Publisher('/clock', Clock, queue_size=10)
        rospy.set_param('/use_sim_time', True)
        try:
            s = Session(self, 'clock_calibrator', {'samples_file': os.path.join(self.dir, 'clock', 'samples.yaml')},
                        tf=True)
        finally:
            rospy.delete_param('/use_sim_time')
        try:
            wait_for(lambda: clock.get_num_connections() > 0, 30, 'the node to subscribe to /clock')

            def run_session(t0, poses):
                for n, k in enumerate(poses):
                    tc = t0 + 1.0 * n
                    R, t = robot_pose(k)
                    for i in range(121):
                        stamp = tc - 0.4 + i / 200.0
                        clock.publish(Clock(rospy.Time.from_sec(stamp)))
                        s.publish_robot(stamp, R, t)
                        if i == 80:
                            s.camera.publish(camera_pose(tc, k))
                        if i % 20 == 0:
                            time.sleep(0.002)
            run_session(2000.0, [0, 1, 2])
            s.wait(lambda st: st.samples == 3, 15, 'three samples at t = 2000 s')
            run_session(1000.0, [3, 4, 5])  # played again from an earlier time
            last = s.wait(lambda st: st.samples == 6, 15, 'three more samples after the clock jumped back')
            self.assertEqual(last.rejected_stale, 0, last.last_rejection)
            self.assertIn('jumped back', s.node.output())
        finally:
            s.kill()
            clock.unregister()

    # ---- a full disk ----
    def small_filesystem(self, path, size):
        """Mounts a tmpfs of `size` bytes at `path` (root only); False when it cannot be mounted."""
        os.makedirs(path, exist_ok=True)
        return subprocess.call(['mount', '-t', 'tmpfs', '-o', 'size=%d' % size, 'tmpfs', path],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) == 0

    def test_03_a_full_disk_loses_no_counted_sample(self):
        disk = os.path.join(self.dir, 'disk')
        if not self.small_filesystem(disk, 8192):
            self.skipTest('cannot mount a tmpfs here (not root?): the write-failure unit test of the samples store '
                          'covers the store; this one needs the real full disk')
        samples_file = os.path.join(disk, 'samples.yaml')
        # The pairs come faster than real time (their stamps run ahead of the clock): not what this test is about.
        params = {'samples_file': samples_file, 'resume': True, 'max_future_s': 1000.0}
        s = Session(self, 'disk_calibrator', params)
        try:
            k = 0
            # Take samples until the disk is full (the atomic write needs the old and the new file at once).
            while True:
                st = s.take_pair(k)
                k += 1
                if st.write_error:
                    break
                self.assertEqual(st.samples, k)
                self.assertEqual(len(load_yaml(samples_file)['samples']), k)
                self.assertLess(k, 60, 'the 8 KiB disk never filled')
            stored = st.samples
            self.assertEqual(stored, k - 1)
            self.assertIn('No space left on device', st.write_error)
            self.assertTrue(any('not written' in w for w in st.warnings), st.warnings)
            # More samples while the disk is full: kept in memory, never counted as stored.
            for _ in range(2):
                st = s.take_pair(k)
                k += 1
            self.assertEqual(st.samples, stored)
            self.assertEqual(len(load_yaml(samples_file)['samples']), stored)
            # ~take_sample answers success: false when its sample is not on disk.
            take = s.service('take_sample', Trigger)
            result = {}
            caller = threading.Thread(target=lambda: result.update(r=take()))
            caller.start()
            time.sleep(0.3)
            s.publish_pair(k, rospy.get_time())  # close to sample k - 1? a request takes it anyway
            k += 1
            caller.join(10)
            self.assertFalse(result['r'].success, result['r'].message)
            self.assertIn('not written', result['r'].message)
            self.assertIn('No space left on device', result['r'].message)

            # SIGKILL now: the file holds exactly what ~status counted as stored.
            s.node.kill(signal.SIGKILL)
            self.assertEqual(len(load_yaml(samples_file)['samples']), stored)
            s.kill()

            # Space again, and a run that fills the disk, then gets space back: the retry writes everything.
            s = Session(self, 'disk_calibrator', params)
            st = s.wait(lambda st: st.samples == stored, 15, 'the resumed samples')
            for _ in range(3):
                st = s.take_pair(k)
                k += 1
            self.assertEqual(st.samples, stored)
            subprocess.check_call(['mount', '-o', 'remount,size=1048576', disk])
            st = s.wait(lambda st: st.samples == stored + 3 and not st.write_error, 15,
                        'the retry to write every sample')
            self.assertEqual(len(load_yaml(samples_file)['samples']), stored + 3)
            s.node.kill(signal.SIGKILL)
            s.kill()
            s = Session(self, 'disk_calibrator', params)
            self.assertEqual(len(s.service('list_samples', ListSamples)().samples), stored + 3)
        finally:
            s.kill()
            subprocess.call(['umount', '-l', disk])

    def test_04_load_samples_refuses_what_is_not_a_file_and_services_keep_answering(self):
        s = Session(self, 'files_calibrator', {'samples_file': os.path.join(self.dir, 'files', 'samples.yaml'),
                                               'mode': 'manual'})
        try:
            fifo = os.path.join(self.dir, 'a_fifo')
            os.mkfifo(fifo)
            huge = os.path.join(self.dir, 'huge.yaml')
            with open(huge, 'wb') as f:
                f.truncate(300 << 20)  # sparse
            os.makedirs(os.path.join(self.dir, 'a_directory'))
            load = s.service('load_samples', FileOperation)
            cases = [(fifo, 'not a regular file (a named pipe)'), ('/dev/zero', 'not a regular file (a character'),
                     (os.path.join(self.dir, 'a_directory'), 'not a regular file (a directory)'),
                     (huge, 'too large')]
            for path, expected in cases:
                t0 = time.time()
                r = load(path)
                self.assertLess(time.time() - t0, 5.0, path)
                self.assertFalse(r.success, path)
                self.assertIn(path, r.message)
                self.assertIn(expected, r.message)
            # A ~take_sample waiting for a pair (none comes) does not hold up the other services.
            take = s.service('take_sample', Trigger)
            result = {}
            caller = threading.Thread(target=lambda: result.update(r=take()))
            caller.start()
            time.sleep(0.5)
            t0 = time.time()
            s.service('list_samples', ListSamples)()
            r = load(fifo)
            self.assertFalse(r.success)
            self.assertLess(time.time() - t0, 1.5, 'services answered while ~take_sample waits')
            self.assertTrue(caller.is_alive(), '~take_sample should still be waiting')
            caller.join(10)
            self.assertFalse(result['r'].success)
        finally:
            s.kill()


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'hardening', Hardening)
