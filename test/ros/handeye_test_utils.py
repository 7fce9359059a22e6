"""Helpers shared by the rostests: start and stop the package's nodes as processes (so a test can kill
and restart them), wait for their services and status, and read the files they write."""
import math
import os
import signal
import subprocess
import time

import roslib.packages
import numpy as np
import rospy
import yaml


def find_exe(name):
    found = roslib.packages.find_node('handeye_ata', name)
    if not found:
        raise RuntimeError('cannot find the executable %s of handeye_ata (built?)' % name)
    return found[0]


def package_dir():
    return roslib.packages.get_pkg_dir('handeye_ata')


class NodeProcess(object):
    """A node started with its private parameters set on the parameter server first."""

    group = False  # the process leads a process group of its own (killed as a whole)

    def __init__(self, exe, name, params, log_dir):
        self.name = name
        if rospy.has_param('/' + name):
            rospy.delete_param('/' + name)
        rospy.set_param('/' + name, params)
        self.log_path = os.path.join(log_dir, '%s.%d.log' % (name, int(time.time() * 1000)))
        self.log = open(self.log_path, 'w')
        env = dict(os.environ, ROSCONSOLE_STDOUT_LINE_BUFFERED='1')  # the log file is complete at any time
        self.proc = subprocess.Popen([find_exe(exe), '__name:=' + name], stdout=self.log, stderr=subprocess.STDOUT,
                                     env=env)

    def alive(self):
        return self.proc.poll() is None

    def kill(self, sig=signal.SIGINT, timeout=10.0):
        if self.alive():
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                if self.group:
                    os.killpg(self.proc.pid, signal.SIGKILL)
                else:
                    self.proc.kill()
                self.proc.wait()
        self.log.close()

    def output(self):
        if not self.log.closed:
            self.log.flush()
        with open(self.log_path) as f:
            return f.read()


def wait_for(predicate, timeout, what, interval=0.05):
    """Polls `predicate` (wall time) until it is true; raises AssertionError naming `what` on timeout."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    raise AssertionError('timed out after %.1f s waiting for %s' % (timeout, what))


class StatusWatcher(object):
    def __init__(self, topic):
        from handeye_ata.msg import Status
        self.last = None
        self.sub = rospy.Subscriber(topic, Status, self._cb, queue_size=10)

    def _cb(self, msg):
        self.last = msg

    def wait(self, predicate, timeout, what):
        return wait_for(lambda: self.last is not None and predicate(self.last) and self.last, timeout, what)


def load_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f)


def run(cmd, timeout=120):
    """Runs a command; returns (exit code, combined output)."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    return p.returncode, p.stdout.decode()


def rotation(axis, deg):
    """Rotation matrix about `axis` by `deg` degrees (Rodrigues)."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    a = math.radians(deg)
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K


def quaternion(R):
    """[x, y, z, w] of a rotation matrix."""
    w = math.sqrt(max(0.0, 1 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    return [x, y, z, w]


class LaunchProcess(NodeProcess):
    """roslaunch of a package launch file with NAME:=VALUE arguments, on the current master (end to end, issue 6);
    kill() stops it and every node it started."""

    group = True

    def __init__(self, launch_file, args, log_dir, name='roslaunch'):
        self.name = name
        self.log_path = os.path.join(log_dir, '%s.%d.log' % (name, int(time.time() * 1000)))
        self.log = open(self.log_path, 'w')
        cmd = ['roslaunch', os.path.join(package_dir(), 'launch', launch_file)] + \
            ['%s:=%s' % kv for kv in args.items()]
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)

    def kill(self, sig=signal.SIGINT, timeout=20.0):
        NodeProcess.kill(self, sig, timeout)


def pose_matrix(translation, rotation_xyzw):
    """4x4 pose from a translation and a quaternion [x, y, z, w]."""
    x, y, z, w = rotation_xyzw
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = translation
    return T


def from_msg(t):
    """4x4 pose of a geometry_msgs/Transform."""
    return pose_matrix([t.translation.x, t.translation.y, t.translation.z],
                       [t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w])


def from_yaml(p):
    """4x4 pose of a file's {translation, rotation: [qx, qy, qz, qw]}."""
    return pose_matrix(p['translation'], p['rotation'])


def pose_error(A, B):
    """Rotation (deg) and translation (mm) between two poses (Eqs. 27-29); atan2 is accurate near 0."""
    R = (np.linalg.inv(B) @ A)[:3, :3]
    s = np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    return math.degrees(math.atan2(s, (np.trace(R) - 1) / 2)), np.linalg.norm(A[:3, 3] - B[:3, 3]) * 1000.0


def play_bag(bag, rate=1.0, timeout=240):
    """rosbag play with its clock, after a 1 s delay (subscribers connect), at `rate`; fails on an error."""
    p = subprocess.run(['rosbag', 'play', '--clock', '-q', '-d', '1', '-r', str(rate), bag], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, timeout=timeout)
    assert p.returncode == 0, p.stdout.decode()


def wait_until_settled(status, timeout):
    """Waits until the calibrator's counts (observations, pending, samples; StatusWatcher `status`) have not
    changed for 2 s and nothing is pending (the detector may still work on the last images); returns the status."""
    last = [None, time.time()]

    def settled():
        s = status.last
        key = s and (s.observations, s.pending, s.samples)
        if key != last[0] or (s and s.pending):
            last[0], last[1] = key, time.time()
        return s is not None and time.time() - last[1] > 2.0
    wait_for(settled, timeout, 'the calibrator to settle')
    return status.last


def collect_while_playing(bag, topics, expected, timeout):
    """Plays `bag` (play_bag) while keeping the messages of `topics` ({name: (topic, type)}) by their header stamp
    (ns); waits until each store named in `expected` ({name: count}) holds that many. Returns {name: {stamp: msg}}."""
    stores = {name: {} for name in topics}
    subs = [rospy.Subscriber(topic, kind, lambda m, n=name: stores[n].__setitem__(m.header.stamp.to_nsec(), m),
                             queue_size=100) for name, (topic, kind) in topics.items()]
    wait_for(lambda: all(s.get_num_connections() > 0 for s in subs), 30, 'publishers of %s' % sorted(topics))
    play_bag(bag)
    wait_for(lambda: all(len(stores[n]) == count for n, count in expected.items()), timeout,
             'a message per image on %s (%s)' % (sorted(expected), expected))
    for s in subs:
        s.unregister()
    return stores


def simulate_session(directory, args, timeout=400):
    """scripts/simulate_bag with `args` into DIRECTORY/session.bag; returns (bag, its truth file's content)."""
    bag = os.path.join(directory, 'session.bag')
    truth = os.path.join(directory, 'session.truth.yaml')
    code, out = run([os.path.join(package_dir(), 'scripts', 'simulate_bag'), '--out', bag, '--truth', truth] +
                    [str(a) for a in args], timeout=timeout)
    assert code == 0, out
    return bag, load_yaml(truth)
