"""handeye_ata.simulation.session: drawn poses, the timeline of pauses and moves, the kinematic error over
time, the image stamps; and the ground-truth file."""
import math

import numpy as np
import pytest
import yaml

from handeye_ata.simulation.bag import write_truth
from handeye_ata.simulation.session import Session, smooth
from handeye_ata.simulation.settings import SimulationError
from handeye_ata.transforms import pose_from_yaml, rotation_angle


@pytest.fixture(scope='module')
def session():
    from handeye_ata.simulation.settings import load_settings
    return Session(load_settings('ecm', (), ['session.poses=6']), 1)


def test_poses_are_in_view_distinct_and_reproducible(session, ecm_settings):
    assert len(session.states) == 6
    poses = [session.robot.pose(q) for q in session.states]
    for i, T in enumerate(poses):
        assert session.visible(T)
        for P in poses[:i]:
            assert rotation_angle(P[:3, :3].T @ T[:3, :3]) >= math.radians(6.0) or \
                np.linalg.norm(P[:3, 3] - T[:3, 3]) >= 0.006
    again = Session(ecm_settings('session.poses=6'), 1)
    np.testing.assert_array_equal(np.array(again.states), np.array(session.states))
    other = Session(ecm_settings('session.poses=6'), 2)
    assert not np.allclose(np.array(other.states), np.array(session.states))


def test_the_robot_holds_still_during_pauses_and_moves_smoothly(session):
    for k in range(session.n):
        start = session.pause_start(k)
        for t in np.linspace(start + 1e-6, start + session.pause - 1e-6, 5):
            state, error = session.state_at(t)
            np.testing.assert_array_equal(state, session.states[k])
            np.testing.assert_array_equal(error, session.errors[k])
    # A move: continuous at both ends, halfway in the middle (cosine profile), error blended the same way. (Stamps
    # near 1.7e9 s resolve 2.4e-7 s: the tolerances allow for that.)
    end = session.pause_start(2) + session.pause
    mid_state, mid_error = session.state_at(end + session.move / 2)
    np.testing.assert_allclose(mid_state, (session.states[2] + session.states[3]) / 2, atol=1e-5)
    np.testing.assert_allclose(mid_error, (session.errors[2] + session.errors[3]) / 2, atol=1e-8)
    near_end, _ = session.state_at(end + session.move - 1e-6)
    np.testing.assert_allclose(near_end, session.states[3], atol=1e-9)
    assert smooth(0.0) == 0.0 and smooth(1.0) == 1.0 and smooth(0.5) == pytest.approx(0.5)
    assert (smooth(1e-3) - smooth(0)) / 1e-3 < 0.01  # at rest when it starts...
    assert (smooth(1) - smooth(1 - 1e-3)) / 1e-3 < 0.01  # ...and when it stops


def test_each_pose_has_its_own_kinematic_error(session):
    errors = np.array(session.errors)
    assert errors.shape == (6, 4) and len({tuple(e) for e in errors}) == 6
    # The reported pose differs from the true one by about that error (jitter is much smaller).
    T_true = session.robot.pose(session.states[0])
    T_reported, _ = session.robot.reported(session.states[0], session.errors[0])
    expected = session.robot.pose(session.states[0] + session.errors[0])
    assert rotation_angle(T_reported[:3, :3].T @ expected[:3, :3]) < \
        0.2 * rotation_angle(T_true[:3, :3].T @ expected[:3, :3])


def test_images_are_centred_in_the_pauses_and_spread_over_the_moves(session):
    stamps = session.image_stamps()
    assert [t for t, _, _ in stamps] == sorted(t for t, _, _ in stamps)
    pauses = [s for s in stamps if s[1] == 'pause']
    moves = [s for s in stamps if s[1] == 'move']
    assert len(pauses) == 6 * 2 and len(moves) == 5 * 1
    for t, _, k in pauses:
        assert session.pause_start(k) < t < session.pause_start(k) + session.pause
    for t, _, k in moves:
        assert session.pause_start(k) + session.pause < t < session.pause_start(k + 1)
    first = [t for t, _, k in pauses if k == 0]
    assert sum(first) / 2 == pytest.approx(session.pause_start(0) + session.pause / 2)
    assert first[1] - first[0] == pytest.approx(1 / session.cam_rate)


def test_a_session_that_cannot_see_the_target_says_so(ecm_settings):
    with pytest.raises(SimulationError, match='only 0 of 3 poses found in 50 draws'):
        Session(ecm_settings('session.poses=3', 'session.max_attempts=50', 'robot.insertion_mm=[120, 124]'), 1)
    with pytest.raises(SimulationError, match='session.poses: at least 3'):
        Session(ecm_settings('session.poses=2'), 1)


def test_the_truth_file_holds_the_ground_truth(session, tmp_path):
    path = tmp_path / 'session.truth.yaml'
    write_truth(session, str(path), str(tmp_path / 'session.bag'), 'abc', 17, None)
    truth = yaml.safe_load(path.read_text())
    np.testing.assert_allclose(pose_from_yaml(truth['transform']), session.hand_eye, atol=1e-8)
    np.testing.assert_allclose(pose_from_yaml(truth['transform_right']), session.hand_eye @ session.left_T_right,
                               atol=1e-8)
    sim = truth['simulation']
    assert sim['seed'] == 1 and sim['images'] == 17 and sim['inputs_sha256'] == 'abc'
    assert sim['joint_names'] == ['outer_yaw', 'outer_pitch', 'insertion', 'outer_roll']
    assert len(sim['pauses']) == 6
    for k, pause in enumerate(sim['pauses']):
        np.testing.assert_allclose(pause['joints'], session.states[k], atol=1e-9)
        np.testing.assert_allclose(pose_from_yaml(pause['robot']), session.robot.pose(session.states[k]), atol=1e-8)
    assert 'published_left_T_right' not in sim
