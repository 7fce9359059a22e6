"""Robot models of the simulator: how poses are drawn, how the robot moves between them, and what it reports
(its kinematic error model).

A model is constructed as Model(settings, rng, scene) (settings.Settings, numpy Generator, scene.Scene) and has:
  joint_names          names of the joints it reports as sensor_msgs/JointState, or None
  draw()               a random state (joints, or the pose itself) within the profile's ranges
  pose(state)          the true base_T_effector of a state
  between(a, b, s)     the state a fraction s in [0, 1] of the way from a to b
  draw_error()         the kinematic error of one pose (blended linearly between poses by the session)
  reported(state, e)   (base_T_effector, joints or None) the robot reports in that state with that error; adds
                       the white jitter of one message
  pause_truth(state)   extra ground truth of a pause for the truth file (e.g. the true joints)
  truth()              extra ground truth of the model for the truth file (e.g. the joint bias)
MODELS maps the settings' robot.model names to the classes.
"""
import math

import numpy as np

from handeye_ata.simulation.settings import SimulationError
from handeye_ata.transforms import interpolate, inv, make_T, perturb, rot, rotvec_matrix

# Per-joint scale of the ECM settings' units (deg, deg, mm, deg) to SI (rad, rad, m, rad).
ECM_UNITS = np.array([math.pi / 180, math.pi / 180, 1e-3, math.pi / 180])


class EcmModel(object):
    """An ECM-like remote-centre-of-motion chain: base origin at the RCM, base z along the endoscope at zero
    yaw and pitch; base_T_effector = Rx(yaw) Ry(pitch) Tz(insertion) Rz(roll). Joints q = [yaw rad, pitch rad,
    insertion m, roll rad]. The reported pose is the forward kinematics of the measured joints: the true joints
    plus a constant bias, a per-pose error and a per-message jitter (robot.joint_bias, joint_error,
    joint_jitter). A chain of other geometry with the same joints overrides fk()."""

    joint_names = ['outer_yaw', 'outer_pitch', 'insertion', 'outer_roll']

    def __init__(self, s, rng, scene=None):
        self.ranges = [math.radians(s.non_negative('robot.yaw_deg')), math.radians(s.non_negative('robot.pitch_deg'))]
        ins = s.get('robot.insertion_mm', length=2) / 1000.0
        if not 0 < ins[0] <= ins[1]:
            raise SimulationError('%s: robot.insertion_mm: expected 0 < min <= max' % s.source)
        self.insertion = ins
        self.roll = math.radians(s.non_negative('robot.roll_deg'))
        self.error = s.get('robot.joint_error', length=4) * ECM_UNITS
        self.jitter = s.get('robot.joint_jitter', length=4) * ECM_UNITS
        self.bias = s.get('robot.joint_bias', length=4) * ECM_UNITS
        if np.any(self.error < 0) or np.any(self.jitter < 0):
            raise SimulationError('%s: robot.joint_error and robot.joint_jitter must not be negative' % s.source)
        self.rng = rng

    @staticmethod
    def fk(q):
        return make_T(rot([1, 0, 0], q[0]) @ rot([0, 1, 0], q[1])) @ make_T(t=[0, 0, q[2]]) @ \
            make_T(rot([0, 0, 1], q[3]))

    def draw(self):
        return np.array([self.rng.uniform(-self.ranges[0], self.ranges[0]),
                         self.rng.uniform(-self.ranges[1], self.ranges[1]),
                         self.rng.uniform(self.insertion[0], self.insertion[1]),
                         self.rng.uniform(-self.roll, self.roll)])

    def pose(self, state):
        return self.fk(state)

    def between(self, a, b, s):
        return a + s * (b - a)  # joint-space move

    def draw_error(self):
        return self.rng.normal(0, 1, 4) * self.error

    def reported(self, state, error):
        """The pose the robot reports: forward kinematics of the joints it measures, and those joints."""
        q = state + self.bias + error + self.rng.normal(0, 1, 4) * self.jitter
        return self.fk(q), q

    def pause_truth(self, state):
        return {'joints': [float('%.9f' % x) for x in state]}

    def truth(self):
        return {'joint_names': list(self.joint_names), 'joint_bias': [float(x) for x in self.bias]}


class CartesianModel(object):
    """Free 6-DoF viewpoints (a KUKA-like arm): the state is the effector pose itself, drawn so that the left
    camera looks at the target from within a cone about its normal. The reported pose is the true one with a
    per-pose error and a per-message jitter right-multiplied (Eq. 26 of the paper), then a constant tool bias
    (robot.pose_error, pose_jitter, tool_bias)."""

    joint_names = None

    def __init__(self, s, rng, scene):
        self.cone = math.radians(s.non_negative('robot.view_cone_deg'))
        d = s.get('robot.distance_mm', length=2) / 1000.0
        if not 0 < d[0] <= d[1]:
            raise SimulationError('%s: robot.distance_mm: expected 0 < min <= max' % s.source)
        self.distance = d
        self.aim = s.non_negative('robot.aim_mm') / 1000.0
        self.roll = math.radians(s.non_negative('robot.roll_deg'))
        e = s.get('robot.pose_error', length=2)
        j = s.get('robot.pose_jitter', length=2)
        if np.any(e < 0) or np.any(j < 0):
            raise SimulationError('%s: robot.pose_error and robot.pose_jitter must not be negative' % s.source)
        self.error = (math.radians(e[0]), e[1] / 1000.0)
        self.jitter = (math.radians(j[0]), j[1] / 1000.0)
        b = s.get('robot.tool_bias', length=6)
        self.bias = make_T(rotvec_matrix(np.radians(b[:3])), b[3:] / 1000.0)
        self.rng = rng
        self.hand_eye = scene.hand_eye
        self.base_T_target = scene.base_T_target
        self.target = scene.target

    def draw(self):
        # A line of sight within the cone about the target normal, towards an aim point near the centre.
        n = self.base_T_target[:3, 2]
        tilt = math.acos(1 - self.rng.uniform(0, 1) * (1 - math.cos(self.cone)))  # uniform over the cap
        helper = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
        u = np.cross(n, helper)
        u /= np.linalg.norm(u)
        z = rot(n, self.rng.uniform(-math.pi, math.pi)) @ (rot(u, tilt) @ n)
        aim_target = self.target.centre + np.array([self.rng.uniform(-self.aim, self.aim),
                                                    self.rng.uniform(-self.aim, self.aim), 0])
        aim = (self.base_T_target @ np.append(aim_target, 1))[:3]
        position = aim - z * self.rng.uniform(self.distance[0], self.distance[1])
        # Optical x roughly along the target's x, then rolled about the line of sight.
        x = self.base_T_target[:3, 0] - (self.base_T_target[:3, 0] @ z) * z
        x /= np.linalg.norm(x)
        R = np.column_stack([x, np.cross(z, x), z])
        R = rot(z, self.rng.uniform(-self.roll, self.roll)) @ R
        return make_T(R, position) @ inv(self.hand_eye)

    def pose(self, state):
        return state

    def between(self, a, b, s):
        return interpolate(a, b, s)

    def draw_error(self):
        return np.concatenate([self.rng.normal(0, 1, 3) * self.error[0], self.rng.normal(0, 1, 3) * self.error[1]])

    def reported(self, state, error):
        jitter = np.concatenate([self.rng.normal(0, 1, 3) * self.jitter[0], self.rng.normal(0, 1, 3) * self.jitter[1]])
        T = perturb(perturb(state, error[:3], error[3:]), jitter[:3], jitter[3:]) @ self.bias
        return T, None

    def pause_truth(self, state):
        return {}

    def truth(self):
        return {}


MODELS = {'ecm': EcmModel, 'cartesian': CartesianModel}


def make_model(s, rng, scene):
    """The robot model the settings' robot.model names."""
    name = s.get('robot.model', str)
    if name not in MODELS:
        raise SimulationError('%s: robot.model: %r (expected %s)' % (s.source, name, ' or '.join(sorted(MODELS))))
    return MODELS[name](s, rng, scene)
