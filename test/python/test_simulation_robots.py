"""handeye_ata.simulation.robots: the ECM-like RCM chain, the KUKA-like free viewpoints and their kinematic
error models."""
import math

import numpy as np
import pytest

from handeye_ata.simulation.robots import MODELS, CartesianModel, EcmModel, make_model
from handeye_ata.simulation.scene import Scene, Target
from handeye_ata.simulation.settings import SimulationError
from handeye_ata.runtime import package_path
from handeye_ata.transforms import inv, make_T, rotation_angle


def Rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def Ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def Rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def ecm(settings):
    return EcmModel(settings, np.random.default_rng(0))


def test_ecm_forward_kinematics_is_the_rcm_chain():
    rng = np.random.default_rng(11)
    for _ in range(20):
        yaw, pitch, ins, roll = rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.03, 0.1), \
            rng.uniform(-2, 2)
        T = EcmModel.fk([yaw, pitch, ins, roll])
        # Rotations about the base x then y at the RCM, insertion along the shaft, roll about it.
        R_shaft = Rx(yaw) @ Ry(pitch)
        np.testing.assert_allclose(T[:3, :3], R_shaft @ Rz(roll), atol=1e-12)
        np.testing.assert_allclose(T[:3, 3], R_shaft @ [0, 0, ins], atol=1e-12)
        # The remote centre of motion: the shaft (effector z) passes through the base origin, `ins` behind the tip.
        np.testing.assert_allclose(T[:3, 3], ins * T[:3, 2], atol=1e-12)
        # Roll turns the endoscope about its shaft: the tip stays where it is.
        np.testing.assert_allclose(EcmModel.fk([yaw, pitch, ins, roll + 1.0])[:3, 3], T[:3, 3], atol=1e-12)


def test_ecm_draws_within_the_ranges(ecm_settings):
    model = ecm(ecm_settings('robot.yaw_deg=10', 'robot.pitch_deg=5', 'robot.insertion_mm=[50, 75]',
                             'robot.roll_deg=45'))
    q = np.array([model.draw() for _ in range(2000)])
    limits = np.radians([10, 5]), [0.050, 0.075], math.radians(45)
    assert np.all(np.abs(q[:, :2]) <= limits[0]) and np.all(np.abs(q[:, 3]) <= limits[2])
    assert np.all((q[:, 2] >= limits[1][0]) & (q[:, 2] <= limits[1][1]))
    # ... and fills them (uniform draws: the extremes are reached within 2 %).
    assert np.all(np.abs(q[:, :2]).max(axis=0) > 0.98 * limits[0])


def test_ecm_reports_the_forward_kinematics_of_biased_noisy_joints(ecm_settings):
    s = ecm_settings('robot.joint_error=[0, 0, 0, 0]', 'robot.joint_jitter=[0, 0, 0, 0]',
                     'robot.joint_bias=[0, 0, 0.5, 0]')
    model = ecm(s)
    q = np.array([0.1, -0.05, 0.06, 0.3])
    T, joints = model.reported(q, np.zeros(4))
    np.testing.assert_allclose(joints, q + [0, 0, 0.0005, 0], atol=1e-15)
    # A mis-homed insertion moves the reported tip 0.5 mm along the shaft.
    true = model.pose(q)
    np.testing.assert_allclose(T[:3, 3] - true[:3, 3], 0.0005 * true[:3, 2], atol=1e-12)
    assert rotation_angle(T[:3, :3].T @ true[:3, :3]) == pytest.approx(0, abs=1e-12)
    assert model.truth() == {'joint_names': ['outer_yaw', 'outer_pitch', 'insertion', 'outer_roll'],
                             'joint_bias': [0.0, 0.0, pytest.approx(0.0005), 0.0]}


def test_ecm_error_and_jitter_have_the_configured_spread(ecm_settings):
    model = ecm(ecm_settings('robot.joint_error=[0.05, 0.05, 0.1, 0.1]',
                             'robot.joint_jitter=[0.002, 0.002, 0.005, 0.004]', 'robot.joint_bias=[0, 0, 0, 0]'))
    sigma_error = np.array([math.radians(0.05), math.radians(0.05), 0.0001, math.radians(0.1)])
    sigma_jitter = np.array([math.radians(0.002), math.radians(0.002), 0.000005, math.radians(0.004)])
    errors = np.array([model.draw_error() for _ in range(4000)])
    np.testing.assert_allclose(errors.std(axis=0), sigma_error, rtol=0.05)
    q = np.array([0.0, 0.0, 0.06, 0.0])
    e = np.array([1e-3, -1e-3, 1e-4, 2e-3])
    jitter = np.array([model.reported(q, e)[1] for _ in range(4000)]) - (q + e)
    np.testing.assert_allclose(jitter.mean(axis=0), 0, atol=4 * sigma_jitter.max() / math.sqrt(4000))
    np.testing.assert_allclose(jitter.std(axis=0), sigma_jitter, rtol=0.05)


@pytest.fixture
def cartesian(kuka_settings):
    def make(*assignments):
        s = kuka_settings(*assignments)
        target = Target(package_path(s.get('target.file', str)))
        base_T_target = make_T(np.diag([1.0, -1.0, -1.0]), [0.55, 0.0, 0.05])  # face down on a table
        scene = Scene(target, base_T_target, s.get('hand_eye', 'pose'))
        return CartesianModel(s, np.random.default_rng(2), scene), scene
    return make


def test_cartesian_viewpoints_look_at_the_target_from_within_the_cone(cartesian):
    model, scene = cartesian('robot.view_cone_deg=35', 'robot.distance_mm=[45, 80]', 'robot.aim_mm=5')
    normal = scene.base_T_target[:3, 2]
    for _ in range(300):
        base_T_camera = model.pose(model.draw()) @ scene.hand_eye
        z = base_T_camera[:3, 2]
        assert math.degrees(math.acos(np.clip(z @ normal, -1, 1))) <= 35.0 + 1e-9
        # The line of sight meets the target plane at the aim point: within 5 mm of the centre, 45-80 mm away.
        target_T_camera = inv(scene.base_T_target) @ base_T_camera
        o, d = target_T_camera[:3, 3], target_T_camera[:3, 2]
        hit = o - o[2] / d[2] * d
        assert np.all(np.abs(hit[:2] - scene.target.centre[:2]) <= 0.005 + 1e-12)
        assert 0.045 - 1e-12 <= np.linalg.norm(hit - o) <= 0.080 + 1e-12


def test_cartesian_reports_the_pose_with_its_error_then_the_tool_bias(cartesian):
    model, _ = cartesian('robot.pose_jitter=[0, 0]', 'robot.tool_bias=[0, 0, 0, 0, 0, 2.0]')
    state = model.draw()
    T, joints = model.reported(state, np.zeros(6))
    assert joints is None
    np.testing.assert_allclose(inv(state) @ T, make_T(t=[0, 0, 0.002]), atol=1e-12)
    # The per-pose error is right-multiplied: a rotation about the flange's own axes.
    T, _ = model.reported(state, np.array([0, 0, 0.01, 0, 0, 0]))
    np.testing.assert_allclose((inv(state) @ T)[:3, :3], make_T(Rz(0.01))[:3, :3], atol=1e-12)


def test_cartesian_error_and_jitter_have_the_configured_spread(cartesian):
    model, _ = cartesian('robot.pose_error=[0.02, 0.05]', 'robot.pose_jitter=[0.001, 0.003]',
                         'robot.tool_bias=[0, 0, 0, 0, 0, 0]')
    errors = np.array([model.draw_error() for _ in range(4000)])
    np.testing.assert_allclose(errors.std(axis=0), [math.radians(0.02)] * 3 + [0.00005] * 3, rtol=0.05)
    state = model.draw()
    moves = np.array([(inv(state) @ model.reported(state, np.zeros(6))[0])[:3, 3] for _ in range(4000)])
    np.testing.assert_allclose(moves.std(axis=0), 0.000003, rtol=0.05)


def test_models_are_chosen_by_name(ecm_settings):
    assert set(MODELS) >= {'ecm', 'cartesian'}
    assert isinstance(make_model(ecm_settings(), np.random.default_rng(0), None), EcmModel)
    with pytest.raises(SimulationError, match="robot.model: 'scara'"):
        make_model(ecm_settings('robot.model=scara'), np.random.default_rng(0), None)
