#!/usr/bin/python3
"""Measures the calibration node's CPU use while it receives TF at 1 kHz (a measurement, not a test:
`make bench-node`). Starts its own master on a free port, the node (robot pose from TF, auto mode), a
publisher of base -> tool at --rate Hz plus target poses at --camera-rate Hz, then reads the node's
utime + stime from /proc/PID/stat over --seconds and the TF rate the node actually received (its
~status robot_poses counter). Everything it starts is stopped by process id at the end."""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

from handeye_ata.runtime import find_executable, free_port


def cpu_seconds(pid):
    with open('/proc/%d/stat' % pid) as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')  # utime + stime (fields 14, 15)


def publish(rate, camera_rate):
    import rospy
    from geometry_msgs.msg import PoseStamped, TransformStamped
    from tf2_msgs.msg import TFMessage
    rospy.init_node('tf_flood', disable_signals=True)
    tf = rospy.Publisher('/tf', TFMessage, queue_size=1000)
    cam = rospy.Publisher('/target_pose', PoseStamped, queue_size=10)
    time.sleep(1.0)
    start = time.time()
    k = 0
    next_camera = start
    while True:
        t = start + k / rate
        delay = t - time.time()
        if delay > 0:
            time.sleep(delay)
        now = rospy.Time.from_sec(t)
        m = TransformStamped()
        m.header.stamp, m.header.frame_id, m.child_frame_id = now, 'base', 'tool'
        a = 0.2 * math.sin(0.5 * t)  # a slow swing, still enough at times to pass the stillness gate
        m.transform.translation.x = 0.3 + 0.01 * math.sin(0.3 * t)
        m.transform.rotation.z, m.transform.rotation.w = math.sin(a / 2), math.cos(a / 2)
        tf.publish(TFMessage([m]))
        if camera_rate > 0 and t >= next_camera:
            next_camera += 1.0 / camera_rate
            c = PoseStamped()
            c.header.stamp = now
            c.pose.position.z, c.pose.orientation.w = 0.3, 1.0
            cam.publish(c)
        k += 1


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--rate', type=float, default=1000.0, help='TF rate, Hz (default %(default)s)')
    parser.add_argument('--camera-rate', type=float, default=20.0, help='target pose rate, Hz (default %(default)s)')
    parser.add_argument('--seconds', type=float, default=20.0, help='measurement window, s (default %(default)s)')
    parser.add_argument('--publisher', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.publisher:
        publish(args.rate, args.camera_rate)
        return 0

    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI='http://localhost:%d' % port)
    os.environ.update(env)
    tmp = tempfile.mkdtemp(prefix='handeye_bench_')
    procs = []
    try:
        procs.append(subprocess.Popen(['rosmaster', '--core', '-p', str(port)], env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))
        time.sleep(1.5)
        node_exe = find_executable('handeye_calibrator')
        node = subprocess.Popen([node_exe, '_robot_source:=tf', '_mode:=auto', '_status_rate_hz:=2.0',
                                 '_samples_file:=' + os.path.join(tmp, 'samples.yaml'),
                                 '_result_file:=' + os.path.join(tmp, 'result.yaml')],
                                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        procs.append(node)
        publisher = subprocess.Popen([sys.executable, os.path.abspath(__file__), '--publisher', '--rate',
                                      str(args.rate), '--camera-rate', str(args.camera_rate)], env=env)
        procs.append(publisher)

        import rospy
        from handeye_ata.msg import Status
        rospy.init_node('bench_tf_cpu', disable_signals=True)
        last = {}
        rospy.Subscriber('/handeye_calibrator/status', Status, lambda s: last.update(s=s, t=time.time()))
        time.sleep(4.0)  # warm-up: connections, buffers full
        if 's' not in last:
            print('bench_tf_cpu: no status from the node', file=sys.stderr)
            return 1
        s0, c0, p0, w0 = last['s'], cpu_seconds(node.pid), cpu_seconds(publisher.pid), time.time()
        time.sleep(args.seconds)
        s1, c1, p1, w1 = last['s'], cpu_seconds(node.pid), cpu_seconds(publisher.pid), time.time()
        wall = w1 - w0
        received = (s1.robot_poses - s0.robot_poses) / wall
        print('node CPU while receiving TF: %.1f %% of one core over %.1f s (%.3f s user+system)'
              % (100.0 * (c1 - c0) / wall, wall, c1 - c0))
        print('TF received by the node: %.0f Hz (publisher asked for %.0f Hz; publisher itself used %.1f %% of a core)'
              % (received, args.rate, 100.0 * (p1 - p0) / wall))
        print('in the window: %d camera observations, %d rejected as moving, %d samples taken'
              % (s1.observations - s0.observations, s1.rejected_moving - s0.rejected_moving, s1.samples - s0.samples))
        return 0
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == '__main__':
    sys.exit(main())
