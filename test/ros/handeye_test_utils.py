"""Helpers shared by the rostests: start and stop the package's nodes as processes (so a test can kill
and restart them), wait for their services and status, and read the files they write. The pose maths and the
package's paths are the package's own (handeye_ata.transforms, handeye_ata.runtime)."""
import os
import signal
import subprocess
import time

import rospy
import yaml

from handeye_ata.runtime import find_executable as find_exe, package_dir, stop_process  # noqa: F401 (for the tests)
from handeye_ata.transforms import pose_error, pose_from_yaml as from_yaml, pose_matrix  # noqa: F401 (for the tests)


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
        stop_process(self.proc, sig, timeout, self.group)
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
        self.received = 0
        self.sub = rospy.Subscriber(topic, Status, self._cb, queue_size=10)

    def _cb(self, msg):
        self.last = msg
        self.received += 1

    def wait(self, predicate, timeout, what):
        return wait_for(lambda: self.last is not None and predicate(self.last) and self.last, timeout, what)


def load_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f)


def run(cmd, timeout=120):
    """Runs a command; returns (exit code, combined output)."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    return p.returncode, p.stdout.decode()


class LaunchProcess(NodeProcess):
    """roslaunch of a package launch file with NAME:=VALUE arguments, on the current master;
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


def from_msg(t):
    """4x4 pose of a geometry_msgs/Transform."""
    return pose_matrix([t.translation.x, t.translation.y, t.translation.z],
                       [t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w])


def play_bag(bag, rate=1.0, timeout=240):
    """rosbag play with its clock, after a 1 s delay (subscribers connect), at `rate`; fails on an error."""
    p = subprocess.run(['rosbag', 'play', '--clock', '-q', '-d', '1', '-r', str(rate), bag], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, timeout=timeout)
    assert p.returncode == 0, p.stdout.decode()


def wait_until_settled(status, timeout):
    """Waits until the calibrator's counts (observations, pending, samples, the current pause's observations;
    StatusWatcher `status`) have not changed for 2 s and nothing is pending (the detector may still work on the last
    images); returns the status. The last pause may still be open: a compute request ends it (compute_and_status)."""
    last = [None, time.time()]

    def settled():
        s = status.last
        key = s and (s.observations, s.pending, s.samples, s.pause_observations)
        if key != last[0] or (s and s.pending):
            last[0], last[1] = key, time.time()
        return s is not None and time.time() - last[1] > 2.0
    wait_for(settled, timeout, 'the calibrator to settle')
    return status.last


def compute_and_status(status, timeout=30, **request):
    """Calls /compute_handeye (which ends a pause still open, as a bag's end does in handeye_from_bag) and returns its
    answer with the calibrator's first status after it (StatusWatcher `status`)."""
    from handeye_ata.srv import ComputeHandEye
    response = rospy.ServiceProxy('/compute_handeye', ComputeHandEye)(**request)
    # Two messages received after the answer: the second was published after it (the first may have been on its way).
    done = status.received
    after = status.wait(lambda s: status.received >= done + 2, timeout, 'a status after the compute')
    return response, after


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
    """simulate_bag with `args` into DIRECTORY/session.bag; returns (bag, its truth file's content)."""
    bag = os.path.join(directory, 'session.bag')
    truth = os.path.join(directory, 'session.truth.yaml')
    code, out = run([find_exe('simulate_bag'), '--out', bag, '--truth', truth] +
                    [str(a) for a in args], timeout=timeout)
    assert code == 0, out
    return bag, load_yaml(truth)
