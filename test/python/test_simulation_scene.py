"""handeye_ata.simulation.scene and Session.visible: which target poses a camera can use."""
import math

import numpy as np
import pytest

from handeye_ata.runtime import package_path
from handeye_ata.simulation.scene import Camera, Target, obliquity
from handeye_ata.simulation.session import Session
from handeye_ata.transforms import inv, make_T, rot

MARGIN, OBLIQUE = 12.0, math.radians(55.0)


@pytest.fixture(scope='module')
def camera():
    return Camera(package_path('config/simulation/endoscope_left.yaml'))


@pytest.fixture(scope='module')
def target():
    return Target(package_path('config/targets/chessboard_9x6_2.5mm.yaml'))


def facing(target, distance, R=np.eye(3), offset=(0.0, 0.0)):
    """camera_T_target with the target centre `distance` ahead on the optical axis (shifted by `offset` in the
    camera's x and y), the target rotated by R about its centre."""
    centre = np.array([offset[0], offset[1], distance])
    return make_T(R, centre - R @ target.centre)


def pixel_margin(camera, camera_T_target, target):
    """The smallest distance (px) of a target point or pattern corner to the image border."""
    px = np.vstack([camera.project(camera_T_target, p)[0] for p in (target.points, target.extent)])
    return min(px.min(), (camera.width - 1 - px[:, 0]).min(), (camera.height - 1 - px[:, 1]).min())


def test_target_points_and_extent(target):
    assert target.points.shape == (54, 3)
    np.testing.assert_allclose(target.points[-1], [8 * 0.0025, 5 * 0.0025, 0])
    # The printed pattern holds every corner.
    assert np.all(target.points[:, :2] > target.extent[0, :2]) and np.all(target.points[:, :2] < target.extent[2, :2])
    np.testing.assert_allclose(target.centre, [0.01, 0.00625, 0])


def test_projection_agrees_with_the_pinhole_on_the_axis(camera, target):
    T = facing(target, 0.06)
    px, z = camera.project(T, target.centre.reshape(1, 3))
    np.testing.assert_allclose(px[0], camera.K[:2, 2], atol=1e-9)  # no distortion on the optical axis
    assert z[0] == pytest.approx(0.06)


def test_a_face_on_target_ahead_is_seen(camera, target):
    T = facing(target, 0.06)
    assert obliquity(T, target) == pytest.approx(0.0, abs=1e-9)
    assert camera.sees(T, target, MARGIN, OBLIQUE)


def test_targets_out_of_view_are_rejected(camera, target):
    assert not camera.sees(facing(target, 0.06, offset=(0.05, 0.0)), target, MARGIN, OBLIQUE)  # beside the image
    assert not camera.sees(facing(target, -0.06), target, MARGIN, OBLIQUE)  # behind the camera
    assert not camera.sees(facing(target, 0.005), target, MARGIN, OBLIQUE)  # closer than 1 cm
    assert not camera.sees(facing(target, 0.015), target, MARGIN, OBLIQUE)  # too close: larger than the image


def test_the_margin_is_kept(camera, target):
    T = facing(target, 0.06, offset=(0.012, 0.0))
    m = pixel_margin(camera, T, target)
    assert 2.0 < m < 100.0
    assert camera.sees(T, target, m - 0.5, OBLIQUE)
    assert not camera.sees(T, target, m + 0.5, OBLIQUE)


def test_the_obliquity_limit(camera, target):
    T = facing(target, 0.07, R=rot([1, 0, 0], math.radians(50.0)))
    assert math.degrees(obliquity(T, target)) == pytest.approx(50.0, abs=1e-6)
    assert camera.sees(T, target, MARGIN, math.radians(55.0))
    assert not camera.sees(T, target, MARGIN, math.radians(45.0))


def test_both_cameras_must_see_the_target(ecm_settings):
    session = Session(ecm_settings('session.poses=3'), 1)
    target, left = session.target, session.left

    def base_T_effector(left_T_target):
        return session.base_T_target @ inv(left_T_target) @ inv(session.hand_eye)

    def sides(T):
        right_T_target = inv(session.left_T_right) @ T
        return (left.sees(T, target, MARGIN, OBLIQUE), session.right.sees(right_T_target, target, MARGIN, OBLIQUE))

    assert session.visible(base_T_effector(facing(target, 0.06)))
    # The right camera is 5 mm along the left camera's x: towards the left border of the left image, the right
    # camera loses the target first; towards the right border, the left camera does.
    found = {}
    for dx in np.arange(0.0, 0.04, 0.0002):
        for sign in (-1, 1):
            T = facing(target, 0.06, offset=(sign * dx, 0.0))
            if sign not in found and sides(T) != (True, True):
                found[sign] = (sides(T), session.visible(base_T_effector(T)))
    assert found[-1] == ((True, False), False)
    assert found[1] == ((False, True), False)
