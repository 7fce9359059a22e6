#!/usr/bin/python3
"""End to end: a short simulated da Vinci session (scripts/simulate_bag: 6 pauses of the ECM, raw stereo images
of the 2.5 mm chessboard, TF and /ECM/measured_cp at 200 Hz with kinematic noise, seed 2) through the whole
pipeline: images -> target_detector (stereo) -> handeye_calibrator (pairing, auto mode) -> /compute_handeye ->
static TF + result YAML, against the simulator's ground truth; handeye_from_bag on the same bag (images detected
offline) must give the same samples and result; handeye_overlay's reprojection errors must be those computed
here from the result file; rviz with rviz/handeye.rviz must run headless and show the overlays."""
import math
import os
import shutil
import sys
import tempfile
import time
import unittest

import cv2
import numpy as np
import rosbag
import rospy
import rostest
import tf2_ros
import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import (LaunchProcess, StatusWatcher, find_exe, from_msg, from_yaml, load_yaml,  # noqa
                                collect_while_playing, package_dir, play_bag, pose_error, run, simulate_session,
                                wait_for, wait_until_settled, compute_and_status)

from handeye_ata.msg import ReprojectionError, TargetDetection, TargetDetectorStatus  # noqa: E402

POSES = 6
SEED = 2
# The live calibration uses both cameras (Algorithm 2, ATA + pose refinement).
STEREO = 'on'
# Error of the live result against the ground truth, stereo, ata + pose refinement: measured 0.231 deg, 0.236 mm on
# this seed; the same 6-pose session with seeds 1-8 gave 0.11-0.33 deg and 0.11-0.44 mm (mono: 0.07-0.34 deg,
# 0.12-0.47 mm), measured with handeye_from_bag, which reproduces the live result exactly. The bounds cover every
# seed measured.
MAX_ROTATION_DEG = 0.4
MAX_TRANSLATION_MM = 0.5


def pose_to_matrix(pose):
    """geometry_msgs/Pose -> 4x4."""
    q = [pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w]
    return from_yaml({'translation': [pose.position.x, pose.position.y, pose.position.z], 'rotation': q})


def interpolate_pose(stamped, t):
    """The pose at t between the two of (stamp, geometry_msgs/Pose) around it: lerp and slerp, as TF does."""
    k = next(j for j in range(1, len(stamped)) if stamped[j][0] >= t)
    (t0, a), (t1, b) = stamped[k - 1], stamped[k]
    s = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
    qa = np.array([a.orientation.x, a.orientation.y, a.orientation.z, a.orientation.w])
    qb = np.array([b.orientation.x, b.orientation.y, b.orientation.z, b.orientation.w])
    if qa.dot(qb) < 0:
        qb = -qb
    angle = math.acos(min(1.0, qa.dot(qb)))
    q = qa if angle < 1e-12 else (math.sin((1 - s) * angle) * qa + math.sin(s * angle) * qb) / math.sin(angle)
    pa = np.array([a.position.x, a.position.y, a.position.z])
    pb = np.array([b.position.x, b.position.y, b.position.z])
    return from_yaml({'translation': list((1 - s) * pa + s * pb), 'rotation': list(q / np.linalg.norm(q))})


class EndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_end_to_end')
        cls.dir = tempfile.mkdtemp(prefix='handeye_end_to_end_')
        cls.bag, cls.truth = simulate_session(cls.dir, ['--poses', POSES, '--seed', SEED])
        sim = cls.truth['simulation']
        cls.topics, cls.frames = sim['topics'], sim['frames']
        cls.samples_file = os.path.join(cls.dir, 'node', 'samples.yaml')
        cls.result_file = os.path.join(cls.dir, 'node', 'result.yaml')
        cls.launch = LaunchProcess('demo.launch', {
            'target_file': sim['target_file'], 'samples_file': cls.samples_file, 'result_file': cls.result_file,
            'left_image': cls.topics['camera.left_image_topic'], 'right_image': cls.topics['camera.right_image_topic'],
            'left_camera_info': cls.topics['camera.left_info_topic'],
            'right_camera_info': cls.topics['camera.right_info_topic'], 'output': 'log'}, cls.dir, 'demo')
        rospy.wait_for_service('/compute_handeye', timeout=60)
        rospy.wait_for_message('/target_detector/status', TargetDetectorStatus, timeout=60)
        cls.status = StatusWatcher('/handeye_calibrator/status')
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)

        play_bag(cls.bag)
        # The detector may still work on the last pair: wait until the calibrator's counts settle. The last pause
        # ends with the compute request (as the bag's end ends it offline); the status after it has every sample.
        wait_until_settled(cls.status, 60)
        cls.response, cls.final = compute_and_status(cls.status, stereo=STEREO)

        # The nodes' parameters, for the offline replay with exactly the same settings.
        cls.calibrator_params = os.path.join(cls.dir, 'calibrator_params.yaml')
        cls.detector_params = os.path.join(cls.dir, 'detector_params.yaml')
        for path, ns in ((cls.calibrator_params, '/handeye_calibrator'), (cls.detector_params, '/target_detector')):
            code, out = run(['rosparam', 'dump', path, ns])
            assert code == 0, out

        # Replay once more with the overlays, collecting what they publish and what the detector detects.
        cls.overlay = LaunchProcess('view.launch', {
            'calibration_file': cls.result_file, 'rviz': 'false', 'detector': 'false', 'use_sim_time': 'true',
            'target_file': sim['target_file'], 'left_image': cls.topics['camera.left_image_topic'],
            'right_image': cls.topics['camera.right_image_topic'],
            'left_camera_info': cls.topics['camera.left_info_topic'],
            'right_camera_info': cls.topics['camera.right_info_topic'], 'output': 'log'}, cls.dir, 'view')
        topics = {}
        for side in ('left', 'right'):
            topics['overlay_' + side] = ('/handeye_overlay_%s/reprojection' % side, ReprojectionError)
            topics['detector_' + side] = ('/target_detector/%s/detection' % side, TargetDetection)
        stores = collect_while_playing(cls.bag, topics, {'overlay_left': sim['images'], 'overlay_right': sim['images']},
                                       30)
        cls.reprojections = {side: stores['overlay_' + side] for side in ('left', 'right')}
        cls.detections = {side: stores['detector_' + side] for side in ('left', 'right')}

    @classmethod
    def tearDownClass(cls):
        for p in ('overlay', 'launch'):
            if hasattr(cls, p):
                getattr(cls, p).kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_01_one_sample_per_pause(self):
        s = self.final
        self.assertEqual(s.samples, POSES, self.launch.output())
        self.assertEqual(s.stereo_extrinsic_source, 'tf')
        self.assertGreater(s.rejected_moving, 0)  # the images taken while the arm moves
        for reason in ('not_finite', 'non_unit_quaternion', 'stale', 'extrapolation', 'gap_too_large',
                       'no_right_match', 'stereo_inconsistent', 'inconsistent', 'short_pause'):
            self.assertEqual(getattr(s, 'rejected_' + reason), 0, reason)
        # The detector's covariances, corners and camera models are in the samples, each the average of its
        # pause's images.
        samples = load_yaml(self.samples_file)
        self.assertEqual(samples['camera_info']['width'], 640)
        self.assertIn('camera_info_right', samples)
        self.assertEqual(len(samples['target_points']), 54)
        for i, sample in enumerate(samples['samples']):
            for key in ('corners', 'corners_right', 'camera_covariance', 'camera_right_covariance'):
                self.assertIn(key, sample, 'sample %d' % i)
            self.assertEqual(len(sample['corners']), 54)
            self.assertGreaterEqual(sample['observations'], 1)

    def test_02_result_against_the_ground_truth(self):
        r = self.response
        self.assertTrue(r.success, r.message)
        self.assertEqual(r.transform.header.frame_id, self.truth['parent_frame'])
        self.assertEqual(r.transform.child_frame_id, self.truth['child_frame'])
        rot, trans = pose_error(from_msg(r.transform.transform), from_yaml(self.truth['transform']))
        print('live result vs ground truth: %.4f deg, %.4f mm (%d samples, residual RMS %.4f deg, %.4f mm)'
              % (rot, trans, r.samples_used, r.residual_rotation_deg, r.residual_translation_mm))
        self.assertLess(rot, MAX_ROTATION_DEG)
        self.assertLess(trans, MAX_TRANSLATION_MM)
        self.assertTrue(r.has_uncertainty)
        self.assertEqual(r.samples_used, POSES)

    def test_03_static_tf_and_result_file(self):
        r = self.response
        parent, child = r.transform.header.frame_id, r.transform.child_frame_id
        wait_for(lambda: self.tf_buffer.can_transform(parent, child, rospy.Time(0)), 10, 'the static TF')
        from_tf = from_msg(self.tf_buffer.lookup_transform(parent, child, rospy.Time(0)).transform)
        result = load_yaml(self.result_file)
        self.assertEqual(result['format'], 'handeye_ata/result-1')
        self.assertEqual(result['parent_frame'], parent)
        self.assertEqual(result['child_frame'], child)
        rot, trans = pose_error(from_yaml(result['transform']), from_tf)
        self.assertLess(rot, 1e-6)
        self.assertLess(trans, 1e-6)
        self.assertEqual(len(load_yaml(self.samples_file)['samples']), POSES)
        # The right camera keeps its one parent, the stereo calibration's TF from the bag: the node does not
        # publish parent -> right when the extrinsic came from TF.
        self.assertTrue(self.response.stereo)
        left, right = self.frames['left'], self.frames['right']
        time.sleep(1.0)  # a second parent would have arrived by now
        t = self.tf_buffer.lookup_transform(left, right, rospy.Time(0)).transform
        rot, trans = pose_error(from_msg(t), from_yaml(self.truth['simulation']['published_left_T_right']))
        self.assertLess(max(rot, trans), 1e-6)
        self.assertEqual(yaml.safe_load(self.tf_buffer.all_frames_as_yaml())[right]['parent'], left)

    def test_04_handeye_from_bag_on_the_images_gives_the_live_result(self):
        samples_out = os.path.join(self.dir, 'offline_samples.yaml')
        result_out = os.path.join(self.dir, 'offline_result.yaml')
        code, text = run([find_exe('handeye_from_bag'), self.bag, '--params', self.calibrator_params,
                          '--detector-params', self.detector_params,
                          '--images', self.topics['camera.left_image_topic'],
                          '--right-images', self.topics['camera.right_image_topic'],
                          '--samples-out', samples_out, '--result-out', result_out])
        self.assertEqual(code, 0, text)
        print(text)
        live = load_yaml(self.samples_file)
        offline = load_yaml(samples_out)
        self.assertEqual([s['stamp'] for s in offline['samples']], [s['stamp'] for s in live['samples']])
        for i, (a, b) in enumerate(zip(offline['samples'], live['samples'])):
            for key in ('robot', 'camera', 'camera_right'):
                rot, trans = pose_error(from_yaml(a[key]), from_yaml(b[key]))
                self.assertLess(rot, 1e-9, 'sample %d %s' % (i, key))
                self.assertLess(trans, 1e-9, 'sample %d %s' % (i, key))
            self.assertEqual(a['observations'], b['observations'], 'sample %d' % i)
            for key in ('corners', 'corners_right', 'camera_covariance', 'camera_right_covariance'):
                self.assertEqual(np.shape(a[key]), np.shape(b[key]), 'sample %d %s' % (i, key))
                scale = max(1.0, float(np.max(np.abs(b[key]))))
                self.assertLess(float(np.max(np.abs(np.array(a[key]) - np.array(b[key])))), 1e-9 * scale,
                                'sample %d %s' % (i, key))
        self.assertEqual(offline['target_points'], live['target_points'])
        self.assertEqual(offline['camera_info'], live['camera_info'])
        rot, trans = pose_error(from_yaml(offline['stereo']), from_yaml(live['stereo']))
        self.assertLess(max(rot, trans), 1e-9)
        rot, trans = pose_error(from_yaml(load_yaml(result_out)['transform']),
                                from_yaml(load_yaml(self.result_file)['transform']))
        self.assertLess(rot, 1e-7)
        self.assertLess(trans, 1e-7)

    @staticmethod
    def predicted(sample, result, camera_T_left=np.eye(4)):
        """Eq. 30 here, independently of the node: the target in the camera from the sample's robot pose."""
        base_T_effector = from_yaml(sample['robot'])
        return camera_T_left @ np.linalg.inv(base_T_effector @ from_yaml(result['transform'])) @ \
            from_yaml(result['target']['pose'])

    def test_05_overlay_reprojection_matches_the_result(self):
        # For every image of a sample's pause the overlay's pose error is the distance of the detected target pose
        # from the one the result predicts (Eq. 30, computed here from the result file and the robot pose at the
        # image's stamp, interpolated from the bag's measured_cp as TF interpolates). Its pixel error is the RMS
        # distance of the detected corners from the corners projected here (OpenCV, the bag's camera_info) from
        # that prediction.
        result = load_yaml(self.result_file)
        samples = load_yaml(self.samples_file)['samples']
        left_T_right = from_yaml(result['stereo_extrinsic']['pose'])
        cams, robot = {}, []
        with rosbag.Bag(self.bag) as bag:
            for side in ('left', 'right'):
                for _, m, _ in bag.read_messages(topics=[self.topics['camera.%s_info_topic' % side]]):
                    cams[side] = (np.array(m.K).reshape(3, 3), np.array(m.D))
                    break
            for _, m, _ in bag.read_messages(topics=[self.topics['robot.pose_topic']]):
                robot.append((m.header.stamp.to_sec(), m.pose))
        worst, checked = 0.0, 0
        for i, s in enumerate(samples):
            for side in ('left', 'right'):
                # The images of this sample's pause (its stamp is their mean; 2 images 0.1 s apart per pause).
                keys = [k for k in self.reprojections[side] if abs(k * 1e-9 - s['stamp']) < 0.2]
                self.assertGreaterEqual(len(keys), s['observations'], 'sample %d %s' % (i, side))
                for key in keys:
                    msg = self.reprojections[side][key]
                    self.assertTrue(msg.has_prediction and msg.has_detection, msg.problem)
                    det = self.detections[side][key]
                    measured = pose_to_matrix(det.pose)
                    base_T_effector = interpolate_pose(robot, key * 1e-9)
                    predicted = (np.eye(4) if side == 'left' else np.linalg.inv(left_T_right)) @ np.linalg.inv(
                        base_T_effector @ from_yaml(result['transform'])) @ from_yaml(result['target']['pose'])
                    rot, trans = pose_error(measured, predicted)
                    self.assertAlmostEqual(msg.rotation_deg, rot, delta=1e-5, msg='sample %d %s' % (i, side))
                    self.assertAlmostEqual(msg.translation_mm, trans, delta=1e-5, msg='sample %d %s' % (i, side))
                    K, D = cams[side]
                    points = np.array([[p.x, p.y, p.z] for p in det.target_points])
                    corners = np.array([[p.x, p.y] for p in det.image_points])
                    rvec, _ = cv2.Rodrigues(predicted[:3, :3])
                    px, _ = cv2.projectPoints(points.reshape(-1, 1, 3), rvec, predicted[:3, 3], K, D)
                    d = np.linalg.norm(px.reshape(-1, 2) - corners, axis=1)
                    self.assertEqual(msg.corners, len(d))
                    self.assertAlmostEqual(msg.rms_px, math.sqrt(np.mean(d ** 2)), delta=1e-4,
                                           msg='sample %d %s' % (i, side))
                    self.assertAlmostEqual(msg.max_px, d.max(), delta=1e-4)
                    worst = max(worst, msg.rms_px)
                    checked += 1
        self.assertGreaterEqual(checked, 2 * len(samples))
        print('overlay reprojection RMS over the %d images of the samples: at most %.3f px' % (checked, worst))
        # A correct calibration predicts the corners within a few pixels (measured: at most 1.1 px here).
        self.assertLess(worst, 3.0)

    def test_06_rviz_shows_the_frames_and_the_overlays(self):
        shot = os.path.join(self.dir, 'rviz.png')
        code, text = run([find_exe('view_screenshot'), '--bag', self.bag,
                          '--calibration-file', self.result_file, '--out', shot, '--settle', '4',
                          '--log-dir', os.path.join(self.dir, 'rviz_logs')], timeout=240)
        self.assertEqual(code, 0, text)
        img = cv2.imread(shot)
        self.assertEqual(img.shape[:2], (1000, 1600))
        dock, view = img[:, :560].astype(int), img[60:950, 600:1560].astype(int)
        b, g, r = dock[..., 0], dock[..., 1], dock[..., 2]
        red = np.count_nonzero((r > 200) & (g < 60) & (b < 60))       # predicted corners
        green = np.count_nonzero((g > 180) & (r < 80) & (b < 80))     # detected corners
        yellow = np.count_nonzero((r > 200) & (g > 200) & (b < 60))   # the figures as text
        print('rviz screenshot: overlay pixels red %d, green %d, yellow %d' % (red, green, yellow))
        self.assertGreater(red, 500)
        self.assertGreater(green, 500)
        self.assertGreater(yellow, 500)
        # The 3D view holds more than its background: the TF axes and names.
        background = np.all(np.abs(view - view[5, 5]) < 10, axis=2) | np.all(np.abs(view - 160) < 40, axis=2)
        self.assertGreater(np.count_nonzero(~background), 2000)

    def test_07_simulate_bag_names_bad_settings(self):
        sim = find_exe('simulate_bag')
        out = os.path.join(self.dir, 'bad.bag')
        for setting, message in (('robot.yaw_dg=3', 'unknown key robot.yaw_dg'),
                                 ('session.poses=2', 'session.poses: at least 3 poses'),
                                 ('robot.insertion_mm=[60, 50]', 'robot.insertion_mm: expected 0 < min <= max'),
                                 ('camera.left_T_right={translation: [0, 0, 0], rotation: [0, 0, 0, 2]}',
                                  'camera.left_T_right: quaternion')):
            code, text = run([sim, '--out', out, '--set', setting])
            self.assertEqual(code, 1, text)
            self.assertIn(message, text)
        # Ranges too tight for six distinct poses: says how many it found.
        code, text = run([sim, '--out', out, '--poses', '6', '--set', 'robot.yaw_deg=0', '--set', 'robot.pitch_deg=0',
                          '--set', 'robot.roll_deg=0', '--set', 'session.max_attempts=200'])
        self.assertEqual(code, 1, text)
        self.assertRegex(text, r'only [0-5] of 6 poses found in 200 draws')
        self.assertFalse(os.path.exists(out))


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'end_to_end', EndToEnd)
