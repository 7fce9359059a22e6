#!/usr/bin/python3
"""Deployment: handeye_publisher (and publish.launch) put a calibration file's transform into TF, from our
result file, from both easy_handeye layouts and from easy_handeye2's .calib; bad files stop it with a clear message.
publish.launch is a drop-in for easy_handeye's: files written as easy_handeye's and easy_handeye2's own save code
writes them publish, with easy_handeye's arguments, the TF easy_handeye's publish.py would. The launch files resolve
to parameters the calibration node knows (dvrk_ecm.launch for dVRK 1.x and 2.x topic names), and calibrate.launch
takes easy_handeye's names as aliases or refuses them with the reason."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest
import tf2_ros
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import NodeProcess, from_msg, package_dir, run, stop_process, wait_for  # noqa: E402

from handeye_ata.transforms import inv, matrix_quaternion, pose_error, pose_matrix, rot  # noqa: E402

S = 0.7071067811865476  # a 90 deg turn about z: quaternion [0, 0, S, S]


def ours(parent, child):
    return ('format: handeye_ata/result-1\nsetup: eye_in_hand\nparent_frame: %s\nchild_frame: %s\n'
            'transform: {translation: [0.05, -0.02, 0.1], rotation: [0, 0, %r, %r]}\nmethod: ata\n'
            % (parent, child, S, S))


def easy_flat(parent, child):
    return ('eye_on_hand: true\nrobot_effector_frame: %s\ntracking_base_frame: %s\n'
            'transformation: {x: 0.05, y: -0.02, z: 0.1, qx: 0.0, qy: 0.0, qz: %r, qw: %r}\n' % (parent, child, S, S))


def easy_nested(parent, child):
    return yaml.safe_dump({'parameters': {'eye_on_hand': False, 'robot_base_frame': parent,
                                          'robot_effector_frame': 'tool0', 'tracking_base_frame': child,
                                          'tracking_marker_frame': 'marker', 'namespace': '/calib_eob/',
                                          'move_group': 'manipulator', 'move_group_namespace': '/'},
                           'transformation': {'x': 0.05, 'y': -0.02, 'z': 0.1, 'qx': 0.0, 'qy': 0.0, 'qz': S,
                                              'qw': S}})


# ---- easy_handeye's and easy_handeye2's files, as their own save code writes them -------------------------------
# Read from IFL-CAMP/easy_handeye (easy_handeye/src/easy_handeye/handeye_calibration.py) and
# marcoesposito1988/easy_handeye2 (easy_handeye2/easy_handeye2/handeye_calibration.py); reproduced, not copied:
# - flat layout (before commit ab23f3a, so before v0.3.0): HandeyeCalibration.to_dict() is {eye_on_hand,
#   tracking_base_frame, robot_effector_frame (eye on hand) or robot_base_frame (eye on base), transformation: {x, y,
#   z, qx, qy, qz, qw}}, written by yaml.dump(..., default_flow_style=False) to ~/.ros/easy_handeye/NAMESPACE.yaml;
# - parameters layout (ab23f3a, in v0.3.0 and every release since): {parameters: vars(HandeyeCalibrationParameters),
#   transformation: {...}}, the parameters being namespace, move_group_namespace, move_group, eye_on_hand, the four
#   frames, and from v0.4.2 on freehand_robot_movement; same dump, same place;
# - easy_handeye2: ~/.ros2/easy_handeye2/calibrations/NAME.calib, rosidl_runtime_py's message_to_yaml of an
#   easy_handeye2_msgs/HandeyeCalibration: {parameters: {name, calibration_type, robot_base_frame,
#   robot_effector_frame, tracking_base_frame, tracking_marker_frame, freehand_robot_movement, move_group_namespace,
#   move_group}, transform: {translation: {x, y, z}, rotation: {x, y, z, w}}}, in field order, block style.
FRAMES = {'robot_base_frame': 'base_link', 'robot_effector_frame': 'tool0', 'tracking_base_frame': 'camera_link',
          'tracking_marker_frame': 'marker'}
# An arbitrary calibration: a rotation of 0.9 rad about a skew axis, a translation in metres.
CALIB = pose_matrix([0.0423, -0.0187, 0.1134], matrix_quaternion(rot([0.3, -0.5, 0.8], 0.9)))


def _transformation(T):
    q = matrix_quaternion(T[:3, :3])
    return {'x': float(T[0, 3]), 'y': float(T[1, 3]), 'z': float(T[2, 3]), 'qx': float(q[0]), 'qy': float(q[1]),
            'qz': float(q[2]), 'qw': float(q[3])}


def easy_handeye_yaml(layout, eye_on_hand, namespace, frames=FRAMES, T=CALIB):
    if layout == 'flat':
        d = {'eye_on_hand': eye_on_hand, 'tracking_base_frame': frames['tracking_base_frame'],
             'transformation': _transformation(T)}
        key = 'robot_effector_frame' if eye_on_hand else 'robot_base_frame'
        d[key] = frames[key]
    else:
        params = {'namespace': namespace, 'move_group_namespace': '/', 'move_group': 'manipulator',
                  'eye_on_hand': eye_on_hand}
        params.update(frames)
        if layout == 'parameters-0.4.2':
            params['freehand_robot_movement'] = False
        d = {'parameters': params, 'transformation': _transformation(T)}
    return yaml.dump(d, default_flow_style=False)


def easy_handeye2_calib(calibration_type, name, frames=FRAMES, T=CALIB):
    q = matrix_quaternion(T[:3, :3])
    frame_keys = ('robot_base_frame', 'robot_effector_frame', 'tracking_base_frame', 'tracking_marker_frame')
    parameters = [('name', name), ('calibration_type', calibration_type)] + [(k, frames[k]) for k in frame_keys] + \
        [('freehand_robot_movement', True), ('move_group_namespace', '/'), ('move_group', 'manipulator')]
    transform = [('translation', [('x', float(T[0, 3])), ('y', float(T[1, 3])), ('z', float(T[2, 3]))]),
                 ('rotation', [('x', float(q[0])), ('y', float(q[1])), ('z', float(q[2])), ('w', float(q[3]))])]

    def mapping(items):  # a mapping in the given order, as message_to_yaml's OrderedDict representer writes it
        return {k: mapping(v) if isinstance(v, list) else v for k, v in items}
    return yaml.dump(mapping([('parameters', parameters), ('transform', transform)]), allow_unicode=True,
                     width=sys.maxsize, default_flow_style=False, sort_keys=False)


def publish_py_tf(text, robot_effector_frame='', robot_base_frame='', tracking_base_frame=''):
    """(parent, child, 4x4 transform) easy_handeye's publish.py publishes for a file and its overriding parameters:
    the parent is robot_effector_frame for an eye-on-hand calibration, robot_base_frame otherwise, each replaced by
    its parameter when not empty, the child tracking_base_frame (or its parameter), the transform the file's."""
    d = yaml.safe_load(text)
    params = d.get('parameters', d)
    tr = d['transformation']
    if params['eye_on_hand']:
        parent = robot_effector_frame or params['robot_effector_frame']
    else:
        parent = robot_base_frame or params['robot_base_frame']
    return (parent, tracking_base_frame or params['tracking_base_frame'],
            pose_matrix([tr['x'], tr['y'], tr['z']], [tr['qx'], tr['qy'], tr['qz'], tr['qw']]))


def easy_handeye2_publisher_tf(text):
    """What easy_handeye2's handeye_publisher publishes: robot_effector_frame -> tracking_base_frame for
    calibration_type eye_in_hand, robot_base_frame -> tracking_base_frame otherwise, the file's transform."""
    d = yaml.safe_load(text)
    p, t = d['parameters'], d['transform']
    parent = p['robot_effector_frame'] if p['calibration_type'] == 'eye_in_hand' else p['robot_base_frame']
    tr, q = t['translation'], t['rotation']
    return parent, p['tracking_base_frame'], pose_matrix([tr['x'], tr['y'], tr['z']], [q['x'], q['y'], q['z'], q['w']])


class Publish(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_publish')
        cls.dir = tempfile.mkdtemp(prefix='handeye_publish_')
        cls.buffer = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.buffer)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def write(self, name, text):
        path = os.path.join(self.dir, name)
        with open(path, 'w') as f:
            f.write(text)
        return path

    def expect_tf(self, parent, child):
        wait_for(lambda: self.buffer.can_transform(parent, child, rospy.Time(0)), 15, 'TF %s -> %s' % (parent, child))
        t = self.buffer.lookup_transform(parent, child, rospy.Time(0)).transform
        self.assertAlmostEqual(t.translation.x, 0.05, places=9)
        self.assertAlmostEqual(t.translation.y, -0.02, places=9)
        self.assertAlmostEqual(t.translation.z, 0.1, places=9)
        self.assertAlmostEqual(abs(t.rotation.z), S, places=9)
        self.assertAlmostEqual(abs(t.rotation.w), S, places=9)
        self.assertAlmostEqual(t.rotation.x, 0.0, places=9)

    def publisher(self, name, params):
        node = NodeProcess('handeye_publisher', name, params, self.dir)
        self.addCleanup(node.kill)
        return node

    def test_our_result_file(self):
        self.publisher('pub_ours', {'calibration_file': self.write('ours.yaml', ours('tool_a', 'camera_a'))})
        self.expect_tf('tool_a', 'camera_a')

    def test_a_stereo_result_publishes_both_cameras(self):
        stereo = ours('tool_s', 'camera_s_left') + (
            'stereo: true\nchild_frame_right: camera_s_right\n'
            'transform_right: {translation: [0.055, -0.02, 0.1], rotation: [0, 0, %r, %r]}\n' % (S, S))
        self.publisher('pub_stereo', {'calibration_file': self.write('stereo.yaml', stereo)})
        self.expect_tf('tool_s', 'camera_s_left')
        wait_for(lambda: self.buffer.can_transform('tool_s', 'camera_s_right', rospy.Time(0)), 15, 'right camera TF')
        t = self.buffer.lookup_transform('tool_s', 'camera_s_right', rospy.Time(0)).transform
        self.assertAlmostEqual(t.translation.x, 0.055, places=9)

    def test_easy_handeye_flat_layout(self):
        self.publisher('pub_flat', {'calibration_file': self.write('flat.yaml', easy_flat('tool_b', 'camera_b'))})
        self.expect_tf('tool_b', 'camera_b')

    def test_easy_handeye_parameters_layout_with_a_frame_override(self):
        path = self.write('nested.yaml', easy_nested('base_c', 'camera_c'))
        self.publisher('pub_nested', {'calibration_file': path})
        self.expect_tf('base_c', 'camera_c')  # eye-on-base: the robot base is the parent
        self.publisher('pub_override', {'calibration_file': path, 'child_frame': 'camera_c2'})
        self.expect_tf('base_c', 'camera_c2')

    def test_publish_launch(self):
        path = self.write('launched.yaml', ours('tool_d', 'camera_d'))
        launch = subprocess.Popen(['roslaunch', 'handeye_ata', 'publish.launch', 'calibration_file:=' + path,
                                   'node_name:=launched_publisher'], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        try:
            self.expect_tf('tool_d', 'camera_d')
        finally:
            launch.send_signal(signal.SIGINT)
            launch.wait(20)

    def test_bad_files_stop_the_publisher_with_a_clear_message(self):
        cases = [({'calibration_file': os.path.join(self.dir, 'missing.yaml')}, 'cannot open'),
                 ({}, 'calibration_file is required'),
                 ({'calibration_file': self.write('bad_q.yaml', easy_flat('t', 'c').replace('qw: %r' % S, 'qw: 2.0'))},
                  'quaternion'),
                 ({'calibration_file': self.write('neither.yaml', 'a: 1\n')}, 'neither a handeye_ata result')]
        for i, (params, message) in enumerate(cases):
            node = self.publisher('pub_bad_%d' % i, params)
            wait_for(lambda: not node.alive(), 15, 'the publisher to exit on a bad file')
            self.assertEqual(node.proc.returncode, 1)
            self.assertIn(message, node.output())

    def launch(self, args, env=None):
        """publish.launch with NAME:=VALUE args (a process group of its own, stopped at the test's end)."""
        log = open(os.path.join(self.dir, 'launch.%d.log' % len(os.listdir(self.dir))), 'w')
        p = subprocess.Popen(['roslaunch', 'handeye_ata', 'publish.launch'] + args, stdout=log,
                             stderr=subprocess.STDOUT, env=dict(os.environ, **(env or {})), start_new_session=True)
        self.addCleanup(lambda: (stop_process(p), log.close()))
        return p, log.name

    def expect_same_tf(self, expected, what):
        parent, child, T = expected
        wait_for(lambda: self.buffer.can_transform(parent, child, rospy.Time(0)), 20,
                 'TF %s -> %s (%s)' % (parent, child, what))
        got = from_msg(self.buffer.lookup_transform(parent, child, rospy.Time(0)).transform)
        rot_deg, trans_mm = pose_error(got, T)
        self.assertLess(rot_deg, 1e-7, what)
        self.assertLess(trans_mm, 1e-7, what)

    def test_easy_handeye_publish_launch_as_a_drop_in(self):
        """publish.launch with easy_handeye's arguments on files as easy_handeye writes them: the default file of
        namespace_prefix in ~/.ros/easy_handeye, the frame overrides, both layouts, both setups."""
        home = os.path.join(self.dir, 'home')
        calib_dir = os.path.join(home, '.ros', 'easy_handeye')
        os.makedirs(calib_dir, exist_ok=True)
        env = {'HOME': home, 'ROS_LOG_DIR': os.path.join(self.dir, 'ros_log')}
        cases = [  # (layout, eye_on_hand, prefix, frames, overrides)
            ('parameters-0.4.2', True, 'my_eh',
             dict(FRAMES, robot_effector_frame='tool_a', tracking_base_frame='cam_a'), {}),
            ('parameters-0.3', False, 'cell', dict(FRAMES, robot_base_frame='base_b', tracking_base_frame='cam_b'),
             {'robot_base_frame': 'world_b', 'tracking_base_frame': 'cam_b2'}),
            ('flat', True, 'old', dict(FRAMES, robot_effector_frame='tool_c', tracking_base_frame='cam_c'),
             {'robot_effector_frame': 'flange_c'}),
            ('flat', False, 'old', dict(FRAMES, robot_base_frame='base_d', tracking_base_frame='cam_d'), {}),
        ]
        for layout, eye_on_hand, prefix, frames, overrides in cases:
            namespace = prefix + ('_eye_on_hand' if eye_on_hand else '_eye_on_base')
            text = easy_handeye_yaml(layout, eye_on_hand, '/%s/' % namespace, frames)
            with open(os.path.join(calib_dir, namespace + '.yaml'), 'w') as f:
                f.write(text)
            args = ['eye_on_hand:=%s' % str(eye_on_hand).lower(), 'namespace_prefix:=' + prefix] + \
                ['%s:=%s' % kv for kv in overrides.items()]
            self.launch(args, env)
            self.expect_same_tf(publish_py_tf(text, **overrides), '%s %s' % (layout, args))

    def test_easy_handeye2_calib_files(self):
        for calibration_type in ('eye_in_hand', 'eye_on_base'):
            frames = {k: v + '_' + calibration_type for k, v in FRAMES.items()}
            text = easy_handeye2_calib(calibration_type, 'my_calib', frames)
            path = self.write(calibration_type + '.calib', text)
            self.launch(['calibration_file:=' + path, 'node_name:=pub2_' + calibration_type])
            self.expect_same_tf(easy_handeye2_publisher_tf(text), calibration_type)

    def test_inverse_publishes_the_camera_as_the_parent(self):
        text = easy_handeye_yaml('parameters-0.4.2', True, '/inv_eye_on_hand/',
                                 dict(FRAMES, robot_effector_frame='tool_i', tracking_base_frame='cam_i'))
        path = self.write('inverse.yaml', text)
        self.launch(['calibration_file:=' + path, 'eye_on_hand:=true', 'inverse:=true', 'node_name:=pub_inverse'])
        parent, child, T = publish_py_tf(text)
        self.expect_same_tf((child, parent, inv(T)), 'inverse')

    def test_easy_handeye_argument_conflicts_are_refused_with_the_reason(self):
        on_base = self.write('on_base.yaml', easy_handeye_yaml('parameters-0.4.2', False, '/x_eye_on_base/'))
        p, log = self.launch(['calibration_file:=' + on_base, 'eye_on_hand:=true', 'node_name:=pub_wrong_setup'])
        wait_for(lambda: p.poll() is not None, 30, 'publish.launch to stop on a file of the other setup')
        with open(log) as f:
            text = f.read()
        self.assertIn('eye-on-base calibration', text)
        self.assertIn('eye_on_hand:=true', text)
        for args, message in (
                (['eye_on_hand:=false', 'robot_effector_frame:=t'],
                 'the parent of an eye-on-base calibration is the robot base'),
                (['calibration_file:=/x.yaml', 'child_frame:=a', 'tracking_base_frame:=b'], 'disagree'),
                (['eye_on_hand:=maybe'], 'must be true or false')):
            code, out = run(['roslaunch', '--ros-args', 'handeye_ata', 'publish.launch'] + args)
            self.assertNotEqual(code, 0, args)
            self.assertIn(message, out, args)
        # Without a file and without eye_on_hand the publisher says what it needs.
        p, log = self.launch(['node_name:=pub_no_file'])
        wait_for(lambda: p.poll() is not None, 30, 'publish.launch to stop without a file')
        with open(log) as f:
            self.assertIn('calibration_file is required', f.read())

    def test_calibrate_launch_takes_easy_handeyes_names(self):
        def dump(*args):
            code, out = run(['roslaunch', '--dump-params', 'handeye_ata', 'calibrate.launch'] + list(args))
            self.assertNotIn('Invalid', out, args)
            return yaml.safe_load(out)
        params = dump('eye_on_hand:=false', 'tracking_base_frame:=cam', 'tracking_marker_frame:=board',
                      'robot_base_frame:=base_link', 'freehand_robot_movement:=true', 'publish_dummy:=false')
        self.assertEqual(params['/handeye_calibrator/setup'], 'eye_on_base')
        self.assertEqual(params['/handeye_calibrator/camera_frame'], 'cam')
        self.assertEqual(params['/handeye_calibrator/target_frame'], 'board')
        self.assertEqual(params['/handeye_calibrator/compute_service'], '/compute_handeye')
        # easy_handeye's namespaces: the node, its services and its compute service under PREFIX_eye_on_hand.
        params = dump('eye_on_hand:=true', 'namespace_prefix:=my_eh')
        self.assertEqual(params['/my_eh_eye_on_hand/setup'], 'eye_in_hand')
        self.assertEqual(params['/my_eh_eye_on_hand/compute_service'], '~compute_handeye')
        code, out = run(['roslaunch', '--args', 'rqt_handeye', 'handeye_ata', 'calibrate.launch', 'gui:=true'])
        self.assertNotIn('Invalid', out)
        for args, message in (
                (['eye_on_hand:=true', 'setup:=eye_on_base'], 'disagree'),
                (['camera_frame:=a', 'tracking_base_frame:=b'], 'disagree'),
                (['freehand_robot_movement:=false'], 'this package does not move the robot'),
                (['move_group:=manipulator'], 'this package does not move the robot'),
                (['start_rviz:=true'], 'view.launch'),
                (['publish_dummy:=true'], 'no placeholder TF'),
                (['rqt_perspective_file:=x.perspective'], 'rqt_handeye'),
                (['gui:=true', 'start_sampling_gui:=false'], 'give one')):
            code, out = run(['roslaunch', '--ros-args', 'handeye_ata', 'calibrate.launch'] + args)
            self.assertNotEqual(code, 0, args)
            self.assertIn(message, out, args)

    def test_launch_files_resolve_to_known_parameters(self):
        with open(os.path.join(package_dir(), 'config', 'handeye_calibrator.yaml')) as f:
            known = set(yaml.safe_load(f)) | {'solver'}

        def dump(*args):
            code, out = run(['roslaunch', '--dump-params', 'handeye_ata'] + list(args))
            self.assertEqual(code, 0, out)
            return yaml.safe_load(out)

        # dvrk_ecm.launch per dVRK version (docs/nodes.md's dVRK table): the robot pose topic, its type's source and
        # base, the video topics, the detector's frames and the stereo extrinsic from both camera_infos.
        decklink = '/jhu_daVinci/%s/decklink/jhu_daVinci_%s/'
        cases = [
            ([], {'robot_pose_topic': '/ECM/local/measured_cp', 'robot_source': 'topic',
                  'robot_base_frame': 'ECM_base', 'check_robot_pose_frame': True,
                  'camera_info_topic': decklink % ('left', 'left') + 'camera_info',
                  'camera_right_info_topic': decklink % ('right', 'right') + 'camera_info',
                  'target_pose_topic': '/target_detector/left/detection',
                  'target_pose_right_topic': '/target_detector/right/detection'},
             decklink % ('left', 'left') + 'image_raw'),
            (['robot_pose:=measured'], {'robot_pose_topic': '/ECM/measured_cp', 'robot_base_frame': 'Cart'}, None),
            (['dvrk_version:=2.0', 'robot_pose:=measured'], {'robot_pose_topic': '/ECM/measured_cp'}, None),
            (['dvrk_version:=1.7'], {'robot_pose_topic': '/dvrk/ECM/position_cartesian_local_current',
                                     'robot_source': 'topic', 'check_robot_pose_frame': False}, None),
            (['dvrk_version:=1.7', 'robot_pose:=measured'],
             {'robot_pose_topic': '/dvrk/ECM/position_cartesian_current', 'robot_base_frame': 'Cart'}, None),
            (['dvrk_version:=1.7', 'compatibility:=v1_3_0'], {'robot_source': 'tf', 'robot_base_frame': 'ECM_base'},
             None),
            (['dvrk_version:=1.7', 'compatibility:=crtk_alpha'],
             {'robot_pose_topic': '/dvrk/ECM/local/measured_cp', 'check_robot_pose_frame': True}, None),
            (['dvrk_version:=2.3', 'rig_name:=rig'], {'camera_info_topic': '/rig/left/camera_info',
                                                      'camera_frame': 'rig_left_optical'}, '/rig/left/image_raw'),
            (['video:=usb'], {'camera_right_info_topic': '/jhu_daVinci/right/camera_info'},
             '/jhu_daVinci/left/image_raw'),
            (['detector:=false', 'stereo_extrinsic:=tf'],
             {'target_pose_topic': '/jhu_daVinci/left/target_pose', 'camera_info_topic': ''}, None),
        ]
        for args, expected, left_image in cases:
            params = dump('dvrk_ecm.launch', *args)
            for key, value in expected.items():
                self.assertEqual(params['/handeye_calibrator/' + key], value, '%s with %s' % (key, args))
            self.assertEqual(params['/handeye_calibrator/still_rotation_deg'], 0.05)  # from config/dvrk_ecm.yaml
            keys = {k.split('/')[2] for k in params if k.startswith('/handeye_calibrator/')}
            self.assertEqual(keys - known, set(), args)
            has_detector = 'detector:=false' not in args
            self.assertEqual('/target_detector/left_camera_frame' in params, has_detector, args)
            if has_detector:
                self.assertEqual(params['/target_detector/left_camera_frame'],
                                 params['/handeye_calibrator/camera_frame'])
                self.assertEqual(params['/target_detector/right_camera_frame'],
                                 params['/handeye_calibrator/camera_right_frame'])
            if left_image:
                code, out = run(['roslaunch', '--args', '/target_detector', 'handeye_ata', 'dvrk_ecm.launch'] + args)
                self.assertEqual(code, 0, out)
                self.assertIn('left/image:=' + left_image, out)
                self.assertIn('left/camera_info:=' + params['/handeye_calibrator/camera_info_topic'], out)
        for launch in (['calibrate.launch', 'mode:=auto'], ['replay.launch', 'bag:=/tmp/x.bag']):
            params = dump(*launch)
            keys = {k.split('/')[2] for k in params if k.startswith('/handeye_calibrator/')}
            self.assertTrue(keys, params)
            self.assertEqual(keys - known, set())
        self.assertEqual(dump('replay.launch', 'bag:=/tmp/x.bag')['/use_sim_time'], True)


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'publish', Publish)
