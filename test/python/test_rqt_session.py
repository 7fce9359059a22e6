"""handeye_ata.rqt_handeye: the views derived from the node's answers (session.py) against independent formulas,
and the plugin's metadata as rqt reads it (plugin.xml exported by package.xml, its class where it says)."""
import importlib
import math
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from handeye_ata import runtime
from handeye_ata.msg import SampleInfo, Status
from handeye_ata.rqt_handeye import session
from handeye_ata.srv import ComputeHandEyeResponse
from handeye_ata.transforms import make_T, matrix_quaternion, rot


def sample(index, stamp, T):
    s = SampleInfo(index=index, stamp=stamp)
    s.robot.translation.x, s.robot.translation.y, s.robot.translation.z = T[:3, 3]
    q = matrix_quaternion(T[:3, :3])
    s.robot.rotation.x, s.robot.rotation.y, s.robot.rotation.z, s.robot.rotation.w = q
    s.camera.rotation.w = 1.0
    return s


def test_the_calibrators_are_the_nodes_with_a_status_of_that_type():
    topics = [['/handeye_calibrator/status', 'handeye_ata/Status'],
              ['/target_detector/status', 'handeye_ata/TargetDetectorStatus'],
              ['/ns/second/status', 'handeye_ata/Status'],
              ['/status', 'handeye_ata/Status'],
              ['/handeye_calibrator/status_other', 'handeye_ata/Status']]
    assert session.find_calibrators(topics) == ['/handeye_calibrator', '/ns/second']


def test_rows_give_the_effector_motion_from_the_previous_sample():
    A = make_T(rot([0, 0, 1], 0.3), [0.1, 0.2, 0.3])
    B = A @ make_T(rot([1, 0, 0], math.radians(12.5)), [0.0, 0.0, 0.0])
    B[:3, 3] = A[:3, 3] + [0.003, -0.004, 0.0]  # 5 mm away
    rows = session.sample_rows([sample(0, 1.0, A), sample(1, 2.5, B)])
    assert rows[0] == (0, 1.0, None, None, False)
    assert rows[1][:2] == (1, 2.5)
    assert rows[1][2] == pytest.approx(12.5, abs=1e-9)
    assert rows[1][3] == pytest.approx(5.0, abs=1e-9)


def test_motion_axes_are_the_robot_motions_of_every_pair_in_the_parent_frame():
    base_T_tool = make_T(rot([0.2, -0.5, 1.0], 0.7), [0.4, 0.1, 0.6])
    # Eye in hand: the motions are those of the effector in its own frame; rotate about its x, then its y.
    poses = [base_T_tool, base_T_tool @ make_T(rot([1, 0, 0], 0.2)),
             base_T_tool @ make_T(rot([1, 0, 0], 0.2)) @ make_T(rot([0, 1, 0], 0.3))]
    axes = session.motion_axes([sample(i, i, T) for i, T in enumerate(poses)], 'eye_in_hand')
    assert len(axes) == 3  # (0, 1), (0, 2), (1, 2)
    axis01, angle01 = axes[0]
    assert abs(abs(axis01[0]) - 1) < 1e-9 and angle01 == pytest.approx(math.degrees(0.2))
    axis12, angle12 = axes[2]
    assert abs(abs(axis12[1]) - 1) < 1e-9 and angle12 == pytest.approx(math.degrees(0.3))
    # Eye on base: the motions are base_T_tool(j) base_T_tool(i)^-1, rotations about axes of the base frame.
    poses = [base_T_tool, make_T(rot([0, 0, 1], 0.25)) @ base_T_tool]
    (axis, angle), = session.motion_axes([sample(i, i, T) for i, T in enumerate(poses)], 'eye_on_base')
    assert abs(abs(axis[2]) - 1) < 1e-9 and angle == pytest.approx(math.degrees(0.25))
    # Below min_rotation_deg a motion carries no axis.
    poses = [base_T_tool, base_T_tool @ make_T(rot([1, 0, 0], math.radians(0.5)))]
    assert session.motion_axes([sample(i, i, T) for i, T in enumerate(poses)], 'eye_in_hand') == []


def test_polar_positions_fold_an_axis_and_its_opposite_together():
    assert session.polar_position([0, 0, 1]) == pytest.approx((0.0, 0.0))
    assert session.polar_position([0, 0, -1])[1] == pytest.approx(0.0)
    assert session.polar_position([1, 0, 0]) == pytest.approx((0.0, 90.0))
    az, from_z = session.polar_position(np.array([0, 1, 1]) / math.sqrt(2))
    assert (az, from_z) == pytest.approx((math.pi / 2, 45.0))
    assert session.polar_position(-np.array([0, 1, 1]) / math.sqrt(2)) == pytest.approx((az, from_z))


def test_residuals_stay_on_their_samples_by_stamp():
    samples = [sample(i, 10.0 + i, np.eye(4)) for i in range(4)]
    res = ComputeHandEyeResponse(success=True)
    res.residuals = [session_residual(0, 0.1, 1.0), session_residual(1, 0.2, 2.0), session_residual(3, 0.4, 4.0)]
    res.rejected = [session_residual(2, 5.0, 50.0)]
    result = session.Result(res, samples)
    # Sample 0 removed afterwards: what was index 1 is now index 0, its residual follows its stamp.
    assert result.residual(11.0) == (0.2, 2.0)
    assert result.rejected(12.0) == (5.0, 50.0)
    assert result.residual(12.0) is None
    assert result.residual(99.0) is None


def test_the_reading_of_a_symmetric_sample_is_the_one_the_compute_used_by_stamp():
    samples = [sample(i, 10.0 + i, np.eye(4)) for i in range(4)]
    for s in samples[1:]:
        s.symmetric = True
    # Before any compute: marked, no reading chosen; a target with one reading shows nothing.
    assert [session.reading_cell(s, None) for s in samples] == ['', 'symmetric', 'symmetric', 'symmetric']
    res = ComputeHandEyeResponse(success=True, symmetric_samples=3, turned=[2], turned_right=[3])
    result = session.Result(res, samples)
    assert [session.reading_cell(s, result) for s in samples] == [
        '', 'as detected', 'turned', 'as detected, right turned to match']
    # Sample 0 removed afterwards: the readings follow their stamps; a sample the compute did not see is unchosen.
    later = [sample(i - 1, 10.0 + i, np.eye(4)) for i in range(1, 4)] + [sample(3, 20.0, np.eye(4))]
    for s in later:
        s.symmetric = True
    assert [session.reading_cell(s, result) for s in later] == [
        'as detected', 'turned', 'as detected, right turned to match', 'symmetric']


def session_residual(index, rot_deg, trans_mm):
    from handeye_ata.msg import Residual
    return Residual(index=index, rotation_deg=rot_deg, translation_mm=trans_mm)


def test_the_result_text_names_the_transform_its_sigmas_validation_and_verdict():
    res = ComputeHandEyeResponse(success=True, message='tool -> camera from 6 samples', has_uncertainty=True,
                                 samples_used=6, motions_used=15, verdict='good: axes spread 60 deg',
                                 result_file='/tmp/r.yaml', warnings=['something to know'])
    res.transform.header.frame_id, res.transform.child_frame_id = 'tool', 'camera'
    res.transform.transform.translation.x = 0.0123456789
    res.transform.transform.rotation.w = 1.0
    res.sigma_rotation_deg = [0.01, 0.02, 0.03]
    res.sigma_translation_mm = [0.1, 0.2, 0.3]
    res.validation.scheme = 'leave-one-out'
    res.validation.median_rotation_deg, res.validation.median_translation_mm = 0.05, 0.25
    text = '\n'.join(session.format_result(res))
    assert 'pose of camera in tool:' in text
    assert '[0.012346, 0.000000, 0.000000] m' in text
    assert '1-sigma rotation [0.010, 0.020, 0.030] deg, translation [0.100, 0.200, 0.300] mm' in text
    assert 'cross-validation (Eq. 30, leave-one-out)' in text and '0.050 deg, 0.250 mm (median)' in text
    assert 'motions: good: axes spread 60 deg' in text
    assert 'warning: something to know' in text
    failed = ComputeHandEyeResponse(success=False, message='need at least 3 samples')
    assert session.format_result(failed) == ['need at least 3 samples']


def test_guidance_gives_the_motion_advice_until_the_node_suggests_a_pose():
    s = Status(samples=1, warnings=['rotate about at least two different axes'], waiting_for=[])
    lines = session.guidance(s, None)
    assert lines == ['take at least 2 more samples, rotating about two different axes',
                     'rotate about at least two different axes']
    res = ComputeHandEyeResponse(success=True, verdict='poor: the rotation axes are nearly parallel')
    s.samples = 5
    assert session.guidance(s, session.Result(res, [])) == [
        'rotate about at least two different axes', 'last verdict: poor: the rotation axes are nearly parallel']


def test_guidance_shows_the_next_pose_first_when_the_node_publishes_one():
    from geometry_msgs.msg import PoseStamped
    s = Status(samples=4, warnings=['rotate more about the tool z axis'])
    pose = PoseStamped()
    pose.header.frame_id = 'ECM_base'
    pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = 0.01, -0.02, 0.125
    pose.pose.orientation.z, pose.pose.orientation.w = math.sin(0.25), math.cos(0.25)
    lines = session.guidance(s, None, pose)
    assert lines[0] == ('next pose of the effector in ECM_base: position [0.0100, -0.0200, 0.1250] m, orientation '
                        '[qx, qy, qz, qw] = [0.0000, 0.0000, %.4f, %.4f]' % (math.sin(0.25), math.cos(0.25)))
    assert lines[1:] == ['rotate more about the tool z axis']
    # The move to it, with the predicted uncertainty, when the status says it (a node with a next-pose advisor).
    if 'next_pose_hint' in Status.__slots__:
        s.next_pose_hint = 'roll +30.0 deg, pitch -8.0 deg'
        s.next_pose_gain = 0.25
        s.predicted_sigma_rotation_deg = [0.01, 0.02, 0.03]
        s.predicted_sigma_translation_mm = [0.1, 0.2, 0.3]
        assert session.guidance(s, None, pose)[1] == (
            'move: roll +30.0 deg, pitch -8.0 deg (then 1-sigma rotation [0.010, 0.020, 0.030] deg, translation '
            '[0.100, 0.200, 0.300] mm: 25 % lower)')


def test_the_samples_line_counts_the_distinct_poses():
    s = Status(samples=5, samples_in_memory=5)
    if 'distinct_poses' not in Status.__slots__:
        return  # built against an older message
    s.distinct_poses = 3
    assert session.sample_count(s) == '5 (3 distinct poses)'
    s.samples_in_memory = 6
    s.write_error = 'disk full'
    assert session.sample_count(s) == '5 (3 distinct poses) on disk, 6 in memory (disk full)'
    s.samples = s.samples_in_memory = 1
    s.distinct_poses = 1
    assert session.sample_count(s) == '1 (1 distinct pose)'
    assert session.sample_count(Status()) == '0'


def test_rejections_are_named_and_only_the_nonzero_ones_listed():
    s = Status(rejected_moving=7, rejected_stale=2)
    assert session.rejections(s) == [('stale (arrived after its stamp was decided)', 2), ('robot moving', 7)]


def test_plugin_xml_is_exported_and_names_the_plugin_class():
    d = runtime.package_dir()
    export = ET.parse(os.path.join(d, 'package.xml')).getroot().find('export')
    rqt = export.find('rqt_gui')
    assert rqt is not None and rqt.get('plugin') == '${prefix}/plugin.xml'
    library = ET.parse(os.path.join(d, 'plugin.xml')).getroot()
    assert library.tag == 'library' and library.get('path') == 'src'
    (cls,) = library.findall('class')
    assert cls.get('base_class_type') == 'rqt_gui_py::Plugin'
    module_name, class_name = cls.get('type').rsplit('.', 1)
    plugin_class = getattr(importlib.import_module(module_name), class_name)
    from handeye_ata.rqt_handeye import plugin
    assert plugin_class is plugin.HandEyePlugin
    if plugin.HAVE_RQT:
        from rqt_gui_py.plugin import Plugin
        assert issubclass(plugin_class, Plugin)
    # `rqt --standalone NAME` runs the one plugin whose class type (or id) contains NAME, case-insensitively
    # (qt_gui's PluginManager.find_plugins_by_name): the README's name must match it.
    lookup = 'handeye_ata.rqt_handeye'
    assert lookup.lower() in cls.get('type').lower()
    assert plugin.plugin_arguments(['--node', '/x', '--other']).node == '/x'
    assert plugin.plugin_arguments([]).node == ''
