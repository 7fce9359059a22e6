"""A simulated calibration session: the scene, the robot's poses (each with the target in view of both cameras
and distinct from the others), the timeline (pause at each pose, smooth moves between them) and the image
stamps."""
import math

import numpy as np

from handeye_ata.runtime import package_path
from handeye_ata.simulation.robots import make_model
from handeye_ata.simulation.scene import Camera, Scene, Target
from handeye_ata.simulation.settings import SimulationError
from handeye_ata.transforms import inv, make_T, rot, rotation_angle


def smooth(s):
    """Cosine velocity profile: starts and stops at rest."""
    return 0.5 - 0.5 * math.cos(math.pi * min(1.0, max(0.0, s)))


class Session(object):
    def __init__(self, settings, seed):
        s = settings
        self.s = s
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.target = Target(package_path(s.get('target.file', str)))
        self.left = Camera(package_path(s.get('camera.left_file', str)))
        right_file = s.get('camera.right_file', str)
        self.right = Camera(package_path(right_file)) if right_file else None
        self.hand_eye = s.get('hand_eye', 'pose')  # effector_T_left
        self.left_T_right = s.get('camera.left_T_right', 'pose')
        self.base_T_target = self.target_pose()
        self.robot = make_model(s, self.rng, Scene(self.target, self.base_T_target, self.hand_eye))
        self.model = s.get('robot.model', str)
        self.n = s.positive('session.poses', int)
        if self.n < 3:
            raise SimulationError('%s: session.poses: at least 3 poses are needed for a calibration' % s.source)
        self.pause = s.positive('session.pause_s')
        self.move = s.positive('session.move_s')
        self.lead = s.non_negative('session.lead_s')
        self.t0 = s.get('session.start_time_s')
        self.rate = s.positive('robot.rate_hz')
        self.cam_rate = s.positive('camera.rate_hz')
        self.per_pause = s.non_negative('camera.images_per_pause', int)
        self.per_move = s.non_negative('camera.images_per_move', int)
        if self.per_pause < 1:
            raise SimulationError('%s: camera.images_per_pause: at least 1' % s.source)
        if (self.per_pause - 1) / self.cam_rate >= self.pause:
            raise SimulationError('%s: camera.images_per_pause / camera.rate_hz do not fit in session.pause_s'
                                  % s.source)
        self.states = self.draw_poses()
        self.errors = [self.robot.draw_error() for _ in range(self.n)]

    def target_pose(self):
        s = self.s
        n = s.get('target.normal', length=3)
        if np.linalg.norm(n) < 1e-9:
            raise SimulationError('%s: target.normal: zero vector' % s.source)
        n = n / np.linalg.norm(n)
        # A rotation taking z to the normal, then the tilt about base x and the yaw about the normal.
        axis = np.cross([0, 0, 1.0], n)
        angle = math.atan2(np.linalg.norm(axis), n[2])
        R0 = rot(axis, angle) if np.linalg.norm(axis) > 1e-9 else (np.eye(3) if n[2] > 0 else rot([1, 0, 0], math.pi))
        R = rot([1, 0, 0], math.radians(s.get('target.tilt_deg'))) @ R0 @ \
            rot([0, 0, 1], math.radians(s.get('target.yaw_deg')))
        centre = s.get('target.position_mm', length=3) / 1000.0
        return make_T(R, centre - R @ self.target.centre)

    def camera_T_target(self, base_T_effector):
        return inv(self.hand_eye) @ inv(base_T_effector) @ self.base_T_target

    def visible(self, base_T_effector):
        """The whole target in view of the left camera and of the right one (if any), with the margin and at most
        the obliquity of the settings."""
        margin = self.s.non_negative('camera.margin_px')
        oblique = math.radians(self.s.positive('camera.max_obliquity_deg'))
        left_T_target = self.camera_T_target(base_T_effector)
        if not self.left.sees(left_T_target, self.target, margin, oblique):
            return False
        return self.right is None or self.right.sees(inv(self.left_T_right) @ left_T_target, self.target, margin,
                                                     oblique)

    def draw_poses(self):
        min_rot = math.radians(self.s.non_negative('session.min_rotation_deg'))
        min_trans = self.s.non_negative('session.min_translation_mm') / 1000.0
        attempts = self.s.positive('session.max_attempts', int)
        states, poses = [], []
        for _ in range(attempts):
            state = self.robot.draw()
            T = self.robot.pose(state)
            if not self.visible(T):
                continue
            if any(rotation_angle(P[:3, :3].T @ T[:3, :3]) < min_rot and np.linalg.norm(P[:3, 3] - T[:3, 3]) < min_trans
                   for P in poses):
                continue
            states.append(state)
            poses.append(T)
            if len(states) == self.n:
                return states
        raise SimulationError('only %d of %d poses found in %d draws with the target in view of both cameras and '
                              'every pose %.1f deg or %.1f mm from the others: widen the ranges, move the target or '
                              'ask for fewer poses' % (len(states), self.n, attempts, math.degrees(min_rot),
                                                       min_trans * 1e3))

    # Timeline: pause 0, move 0 -> 1, pause 1, ..., pause n-1.
    def pause_start(self, k):
        return self.t0 + k * (self.pause + self.move)

    def end(self):
        return self.pause_start(self.n - 1) + self.pause

    def state_at(self, t):
        """True robot state and the kinematic error at time t."""
        if t <= self.t0:
            return self.states[0], self.errors[0]
        k = min(self.n - 1, int((t - self.t0) // (self.pause + self.move)))
        into = t - self.pause_start(k)
        if into <= self.pause or k == self.n - 1:
            return self.states[k], self.errors[k]
        s = smooth((into - self.pause) / self.move)
        error = self.errors[k] + s * (self.errors[k + 1] - self.errors[k])
        return self.robot.between(self.states[k], self.states[k + 1], s), error

    def image_stamps(self):
        """(stamp, 'pause' or 'move', pose index) of every image: per_pause centred in each pause at the camera
        rate, per_move evenly spread over each move."""
        stamps = []
        for k in range(self.n):
            centre = self.pause_start(k) + self.pause / 2
            for j in range(self.per_pause):
                stamps.append((centre + (j - (self.per_pause - 1) / 2) / self.cam_rate, 'pause', k))
            if k < self.n - 1:
                for j in range(self.per_move):
                    t = self.pause_start(k) + self.pause + (j + 1) * self.move / (self.per_move + 1)
                    stamps.append((t, 'move', k))
        return sorted(stamps)
