"""handeye_ata.transforms: the pose maths the simulator, the demo and the rostests share."""
import math

import numpy as np
import pytest

from handeye_ata import transforms as tf


def axis_angle_quaternion(axis, angle):
    """[qx, qy, qz, qw] of a rotation by `angle` about `axis`, from the half-angle definition."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.append(k * math.sin(angle / 2), math.cos(angle / 2))


def random_rotations(n, seed=3):
    rng = np.random.default_rng(seed)
    return [(rng.normal(size=3), rng.uniform(0, math.pi)) for _ in range(n)]


@pytest.mark.parametrize('axis,angle', random_rotations(20) + [([1, 0, 0], math.pi - 1e-3), ([0, 1, 0], math.pi - 1e-3),
                                                               ([0, 0, 1], math.pi - 1e-3), ([1, 1, 0], math.pi),
                                                               ([0, 0, 1], 0.0)])
def test_quaternion_and_rotation_vector_give_the_same_matrix(axis, angle):
    R = tf.quaternion_matrix(axis_angle_quaternion(axis, angle))
    np.testing.assert_allclose(R, tf.rot(axis, angle), atol=1e-12)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)


@pytest.mark.parametrize('axis,angle', random_rotations(20, seed=5) + [([1, 0, 0], math.pi - 1e-4),
                                                                       ([0, 1, 0], math.pi - 1e-4),
                                                                       ([0, 0, 1], math.pi - 1e-4), ([0, 0, 1], 0.0)])
def test_matrix_quaternion_inverts_quaternion_matrix_on_every_branch(axis, angle):
    q = axis_angle_quaternion(axis, angle)
    back = tf.matrix_quaternion(tf.quaternion_matrix(q))
    assert back[3] >= 0
    np.testing.assert_allclose(back, q if q[3] >= 0 else -q, atol=1e-12)


def test_rotation_angle_is_accurate_near_zero_and_near_pi():
    for angle in (1e-9, 1e-6, 0.3, 2.0, math.pi - 1e-7):
        assert tf.rotation_angle(tf.rot([0.3, -1, 2], angle)) == pytest.approx(angle, rel=1e-6)
    assert tf.rotation_angle(np.eye(3)) == 0.0


def test_log_rotation_inverts_rotvec_matrix():
    for axis, angle in random_rotations(20, seed=7):
        v = np.asarray(axis) / np.linalg.norm(axis) * angle
        np.testing.assert_allclose(tf.log_rotation(tf.rotvec_matrix(v)), v, atol=1e-9)
    # At pi the axis' sign is free: the rotation must come back.
    R = tf.rot([1, 2, 3], math.pi)
    np.testing.assert_allclose(tf.rotvec_matrix(tf.log_rotation(R)), R, atol=1e-9)


def test_inverse_and_composition():
    T = tf.make_T(tf.rot([1, 2, 3], 0.7), [0.1, -0.2, 0.3])
    np.testing.assert_allclose(T @ tf.inv(T), np.eye(4), atol=1e-15)
    np.testing.assert_allclose(tf.inv(T), np.linalg.inv(T), atol=1e-14)


def test_interpolate_is_slerp_and_lerp():
    A = tf.make_T(tf.rot([0, 0, 1], 0.2), [0.0, 0.0, 0.0])
    B = tf.make_T(tf.rot([0, 0, 1], 1.0), [0.1, 0.2, -0.4])
    np.testing.assert_allclose(tf.interpolate(A, B, 0.0), A, atol=1e-15)
    np.testing.assert_allclose(tf.interpolate(A, B, 1.0), B, atol=1e-12)
    np.testing.assert_allclose(tf.interpolate(A, B, 0.25), tf.make_T(tf.rot([0, 0, 1], 0.4), [0.025, 0.05, -0.1]),
                               atol=1e-12)


def test_perturb_right_multiplies():
    T = tf.make_T(tf.rot([1, 0, 0], 0.5), [1.0, 2.0, 3.0])
    P = tf.perturb(T, [0, 0, 0.1], [0.01, 0, 0])
    np.testing.assert_allclose(tf.inv(T) @ P, tf.make_T(tf.rot([0, 0, 1], 0.1), [0.01, 0, 0]), atol=1e-12)


def test_pose_error_in_degrees_and_millimetres():
    A = tf.make_T(tf.rot([1, 1, 0], 0.3), [0.01, 0.02, 0.03])
    B = A @ tf.make_T(tf.rot([0, 1, 2], math.radians(3.0)))
    B[:3, 3] += [0.0, 0.002, 0.0]
    rot, trans = tf.pose_error(A, B)
    assert rot == pytest.approx(3.0, rel=1e-9)
    assert trans == pytest.approx(2.0, rel=1e-9)
    assert tf.pose_error(B, A) == pytest.approx((rot, trans))


def test_pose_yaml_round_trip_and_bad_poses():
    T = tf.make_T(tf.rot([1, -2, 0.5], 2.5), [0.1, -0.2, 0.3])
    node = tf.pose_to_yaml(T)
    np.testing.assert_allclose(tf.pose_from_yaml(node), T, atol=1e-8)
    np.testing.assert_allclose(tf.pose_matrix(node['translation'], node['rotation']), T, atol=1e-8)
    with pytest.raises(ValueError, match='norm 1.1'):
        tf.pose_from_yaml({'translation': [0, 0, 0], 'rotation': [0, 0, 0, 1.1]})
    with pytest.raises(ValueError, match='3 translation and 4 rotation'):
        tf.pose_from_yaml({'translation': [0, 0], 'rotation': [0, 0, 0, 1]})
    with pytest.raises(ValueError, match='expected {translation'):
        tf.pose_from_yaml({'translation': [0, 0, 0]})
    assert not tf.is_pose({'translation': [0, 0, 0], 'rotation': [0, 0, 0, 1], 'x': 1})
