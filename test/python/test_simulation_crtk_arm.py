"""handeye_ata.simulation.crtk_arm without ROS: the simulated ECM's move_jp (refused outside the joint limits, a
smooth move that ends at the goal, busy while it lasts), a stalled move, and what it reports (the kinematic error)."""
import numpy as np
import pytest

from handeye_ata.simulation.crtk_arm import ArmError, SimulatedArm, joint_limits


def test_a_move_ends_at_the_goal_and_is_busy_while_it_lasts(ecm_settings):
    arm = SimulatedArm(ecm_settings(), 1)
    lower, upper = joint_limits(arm.robot)
    np.testing.assert_allclose(arm.q, (lower + upper) / 2)
    goal = lower + 0.25 * (upper - lower)
    assert arm.command(goal, 10.0) is None
    assert arm.busy()
    duration = arm.motion.duration
    middle = arm.state(10.0 + duration / 2)
    assert np.all(np.abs(middle - goal) > 1e-6)  # on its way, every joint
    np.testing.assert_allclose(arm.state(10.0 + duration + 1e-3), goal)
    assert not arm.busy()
    assert arm.moves == 1


def test_a_goal_outside_the_limits_is_refused_and_the_arm_stays(ecm_settings):
    arm = SimulatedArm(ecm_settings(), 1)
    lower, upper = joint_limits(arm.robot)
    start = arm.q.copy()
    error = arm.command(upper + np.array([0.0, 0.0, 0.01, 0.0]), 0.0)
    assert 'outside the joint limits' in error
    assert 'expected 4' in arm.command([0.0, 0.0], 0.0)
    assert not arm.busy()
    np.testing.assert_array_equal(arm.state(5.0), start)
    with pytest.raises(ArmError):
        SimulatedArm(ecm_settings(), 1, start=upper + 0.1)


def test_a_stalled_move_never_completes(ecm_settings):
    arm = SimulatedArm(ecm_settings(), 1, stall_moves=[2])
    lower, upper = joint_limits(arm.robot)
    assert arm.command(lower + 0.4 * (upper - lower), 0.0) is None
    arm.state(100.0)
    assert not arm.busy()
    goal = lower + 0.6 * (upper - lower)
    assert arm.command(goal, 100.0) is None
    stuck = arm.state(1e6)
    assert arm.busy()
    assert np.linalg.norm(stuck - goal) > 1e-3


def test_the_reported_pose_carries_the_kinematic_error(ecm_settings):
    arm = SimulatedArm(ecm_settings(), 1)
    true_T, T, joints = arm.reported(0.0)
    np.testing.assert_allclose(true_T, arm.robot.pose(arm.q))
    assert not np.allclose(T, true_T, atol=1e-7)
    assert np.linalg.norm(T[:3, 3] - true_T[:3, 3]) < 0.005  # the profile's errors are small
    assert len(joints) == 4
