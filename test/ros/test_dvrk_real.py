#!/usr/bin/python3
"""A simulated session as a real dVRK 2.2 with setup joints publishes it (simulate_bag --profile dvrk_real: TF
Cart -> ECM and Cart -> ECM_base, /ECM/measured_cp in Cart, /ECM/local/measured_cp in ECM_base, gscam's DeckLink
topic names with /decklink_frame on both channels, camera_info whose R and P come from OpenCV's stereoRectify of the
calibrated pair, no TF left -> right) through launch/dvrk_ecm.launch with its defaults (only the session's files,
the bag's clock and the log output given): detector and calibrator come up on the dVRK's names, the stereo
extrinsic comes from the two camera_infos within 0.05 deg / 0.05 mm of the truth, the calibration is within the
bound measured over 8 seeds, and the overlays match each image to its calibrated camera although both channels
carry one frame_id."""
import os
import shutil
import sys
import tempfile
import unittest

import numpy as np
import rosbag
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import (LaunchProcess, StatusWatcher, collect_while_playing, from_msg, from_yaml,  # noqa
                                load_yaml, play_bag, pose_error, simulate_session, wait_until_settled,
                                compute_and_status)

from handeye_ata.msg import ReprojectionError, TargetDetectorStatus  # noqa: E402

POSES = 8
# The seed of the session: the test's ~seed (dvrk_real.test's `seed` argument, default 3), so that
# `rostest handeye_ata dvrk_real.test seed:=N` measures another.
DEFAULT_SEED = 3
# Error of the live result (ATA stereo + pose refinement, the defaults) against the ground truth. Measured over
# seeds 1-8 with `rostest handeye_ata dvrk_real.test seed:=N`, 8 samples each: 0.053-0.330 deg, 0.039-0.295 mm
# (seed 3: 0.099 deg, 0.241 mm). The bounds cover every seed measured.
MAX_ROTATION_DEG = 0.4
MAX_TRANSLATION_MM = 0.35
# The stereo extrinsic the calibrator takes from the two camera_infos, against the true one (the simulated stereo
# calibration errs by 0.01 deg / 0.01 mm per axis; measured over seeds 1-8: at most 0.029 deg, 0.031 mm, and the
# refined one in the result at most 0.018 deg, 0.021 mm).
MAX_STEREO_DEG = 0.05
MAX_STEREO_MM = 0.05


class DvrkReal(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_dvrk_real')
        cls.seed = int(rospy.get_param('~seed', DEFAULT_SEED))
        cls.dir = tempfile.mkdtemp(prefix='handeye_dvrk_real_')
        cls.bag, cls.truth = simulate_session(cls.dir, ['--profile', 'dvrk_real', '--poses', POSES, '--seed', cls.seed])
        sim = cls.truth['simulation']
        cls.topics, cls.frames = sim['topics'], sim['frames']
        cls.samples_file = os.path.join(cls.dir, 'node', 'samples.yaml')
        cls.result_file = os.path.join(cls.dir, 'node', 'result.yaml')
        # dvrk_ecm.launch with its defaults: dVRK 2.2, rig jhu_daVinci, DeckLink video, local/measured_cp.
        cls.launch = LaunchProcess('dvrk_ecm.launch', {
            'use_sim_time': 'true', 'samples_file': cls.samples_file, 'result_file': cls.result_file,
            'output': 'log'}, cls.dir, 'dvrk_ecm')
        rospy.wait_for_service('/compute_handeye', timeout=60)
        rospy.wait_for_message('/target_detector/status', TargetDetectorStatus, timeout=60)
        cls.status = StatusWatcher('/handeye_calibrator/status')
        cls.before = cls.status.wait(lambda s: True, 20, 'a status message')

        # At half speed: on a loaded machine a detection that lags max_age_s (2 s of bag time) behind the robot poses
        # could miss its pause, which has only two images.
        play_bag(cls.bag, 0.5)
        wait_until_settled(cls.status, 90)
        cls.detector_status = rospy.wait_for_message('/target_detector/status', TargetDetectorStatus, timeout=10)
        # The last pause ends with the compute request (as the bag's end ends it offline).
        cls.response, cls.final = compute_and_status(cls.status)

        # The overlays on the same images (view.launch, the dVRK's topics), each told its camera's frame: both
        # channels' images carry /decklink_frame.
        cls.overlay = LaunchProcess('view.launch', {
            'calibration_file': cls.result_file, 'rviz': 'false', 'detector': 'false', 'publish_calibration': 'false',
            'use_sim_time': 'true', 'target_file': sim['target_file'],
            'left_image': cls.topics['camera.left_image_topic'], 'right_image': cls.topics['camera.right_image_topic'],
            'left_camera_info': cls.topics['camera.left_info_topic'],
            'right_camera_info': cls.topics['camera.right_info_topic'],
            'left_camera_frame': cls.frames['left'], 'right_camera_frame': cls.frames['right'], 'output': 'log'},
            cls.dir, 'view')
        overlays = {side: ('/handeye_overlay_%s/reprojection' % side, ReprojectionError) for side in ('left', 'right')}
        images = {'left': sim['images'], 'right': sim['images']}
        cls.reprojections = collect_while_playing(cls.bag, overlays, images, 60)

    @classmethod
    def tearDownClass(cls):
        for p in ('overlay', 'launch'):
            if hasattr(cls, p):
                getattr(cls, p).kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_01_the_status_named_the_dvrk_inputs_before_they_came(self):
        waiting = list(self.before.waiting_for)
        self.assertIn('robot poses on /ECM/local/measured_cp (geometry_msgs/PoseStamped or TransformStamped, frame '
                      'ECM_base)', waiting)
        self.assertIn('target poses on /target_detector/left/detection (geometry_msgs/PoseStamped, '
                      'TransformStamped, PoseWithCovarianceStamped or handeye_ata/TargetDetection, frame '
                      'jhu_daVinci_left_optical)', waiting)
        self.assertTrue(any(w.startswith('the stereo extrinsic: TF jhu_daVinci_left_optical -> jhu_daVinci_right_'
                                         'optical, or sensor_msgs/CameraInfo on /jhu_daVinci/left/decklink/'
                                         'jhu_daVinci_left/camera_info') for w in waiting), waiting)

    def test_02_one_sample_per_pause_on_the_dvrk_names(self):
        s = self.final
        self.assertEqual(s.samples, POSES, '%s\n%s' % (s, self.detector_status))
        self.assertEqual(s.stereo_extrinsic_source, 'camera_info')
        self.assertEqual(list(s.waiting_for), [])
        # local/measured_cp is in robot_base_frame ECM_base, the detector's poses in the camera frames: no warning.
        problems = ('not robot_base_frame', 'from TF', 'camera_info', 'has type')
        self.assertFalse([w for w in s.warnings if any(p in w for p in problems)], s.warnings)
        self.assertEqual(s.rejected_wrong_frame, 0)
        self.assertGreater(s.rejected_moving, 0)  # the images taken while the arm moves

    def test_03_result_against_the_ground_truth(self):
        r = self.response
        self.assertTrue(r.success, r.message)
        self.assertTrue(r.stereo)
        self.assertEqual(r.transform.header.frame_id, 'ECM')
        self.assertEqual(r.transform.child_frame_id, self.truth['child_frame'])
        rot, trans = pose_error(from_msg(r.transform.transform), from_yaml(self.truth['transform']))
        print('dvrk_real seed %d: live result vs ground truth %.4f deg, %.4f mm (%d samples)'
              % (self.seed, rot, trans, r.samples_used))
        self.assertLess(rot, MAX_ROTATION_DEG)
        self.assertLess(trans, MAX_TRANSLATION_MM)
        rot, trans = pose_error(from_msg(r.transform_right.transform), from_yaml(self.truth['transform_right']))
        self.assertLess(rot, MAX_ROTATION_DEG)
        self.assertLess(trans, MAX_TRANSLATION_MM + MAX_STEREO_MM)

    def test_04_stereo_extrinsic_from_the_rectified_camera_infos(self):
        truth = from_yaml(self.truth['stereo_extrinsic']['pose'])
        # What the calibrator took from the two camera_infos (the samples file's `stereo`)...
        given = from_yaml(load_yaml(self.samples_file)['stereo'])
        rot, trans = pose_error(given, truth)
        print('dvrk_real seed %d: stereo extrinsic from camera_info vs the truth %.4f deg, %.4f mm'
              % (self.seed, rot, trans))
        self.assertLess(rot, MAX_STEREO_DEG)
        self.assertLess(trans, MAX_STEREO_MM)
        # ...is exactly the stereo calibration the camera_infos were rectified with...
        rot, trans = pose_error(given, from_yaml(self.truth['simulation']['published_left_T_right']))
        self.assertLess(rot, 1e-6)
        self.assertLess(trans, 1e-6)
        # ...and the result's (the pose refinement adjusts it within its prior) stays as close to the truth.
        result = load_yaml(self.result_file)
        self.assertEqual(result['stereo_extrinsic']['source'], 'samples file')
        rot, trans = pose_error(from_yaml(result['stereo_extrinsic']['pose']), truth)
        print('dvrk_real seed %d: the result\'s stereo extrinsic vs the truth %.4f deg, %.4f mm'
              % (self.seed, rot, trans))
        self.assertLess(rot, MAX_STEREO_DEG)
        self.assertLess(trans, MAX_STEREO_MM)
        # ...which the right P's baseline alone (the pose between the rectified frames) misses by far.
        with rosbag.Bag(self.bag) as bag:
            infos = {}
            for topic, m, _ in bag.read_messages(topics=[self.topics['camera.left_info_topic'],
                                                         self.topics['camera.right_info_topic']]):
                infos[topic] = m
        right = infos[self.topics['camera.right_info_topic']]
        self.assertEqual(right.header.frame_id, '/decklink_frame')
        self.assertFalse(np.allclose(np.array(right.R).reshape(3, 3), np.eye(3), atol=1e-3))
        baseline_only = np.eye(4)
        baseline_only[0, 3] = -right.P[3] / right.P[0]
        rot, trans = pose_error(baseline_only, from_yaml(self.truth['stereo_extrinsic']['pose']))
        self.assertGreater(rot, 0.5)

    def test_05_overlays_match_each_channel_to_its_camera(self):
        worst = 0.0
        for side in ('left', 'right'):
            detected = [m for m in self.reprojections[side].values() if m.has_detection]
            self.assertGreaterEqual(len(detected), POSES * 2, side)
            for m in detected:
                self.assertEqual(m.header.frame_id, '/decklink_frame')
                self.assertTrue(m.has_prediction, '%s: %s' % (side, m.problem))
                self.assertEqual(m.problem, '')
                worst = max(worst, m.rms_px)
        print('dvrk_real seed %d: overlay RMS at most %.3f px' % (self.seed, worst))
        self.assertLess(worst, 3.0)  # measured over seeds 1-8: at most 2.2 px


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'dvrk_real', DvrkReal)
