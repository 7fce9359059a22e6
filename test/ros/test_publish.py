#!/usr/bin/python3
"""Deployment: handeye_publisher (and publish.launch) put a calibration file's transform into TF, from our
result file and from both easy_handeye layouts; bad files stop it with a clear message. The launch files
resolve to parameters the calibration node knows (dvrk_ecm.launch for dVRK 1.x and 2.x topic names)."""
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
from handeye_test_utils import NodeProcess, package_dir, run, wait_for  # noqa: E402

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

    def test_launch_files_resolve_to_known_parameters(self):
        with open(os.path.join(package_dir(), 'config', 'handeye_calibrator.yaml')) as f:
            known = set(yaml.safe_load(f)) | {'solver'}

        def dump(*args):
            code, out = run(['roslaunch', '--dump-params', 'handeye_ata'] + list(args))
            self.assertEqual(code, 0, out)
            return yaml.safe_load(out)

        # dvrk_ecm.launch per dVRK version (the README's dVRK table): the robot pose topic, its type's source and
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
