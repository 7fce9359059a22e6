"""What the cameras look at: the calibration target (its corner points and printed extent), the cameras'
models, and whether a target pose is usable in an image (in view with a margin, not too oblique)."""
import math

import numpy as np

from handeye_ata.simulation.settings import SimulationError, load_yaml_file


class Target(object):
    """A target file (config/targets/*.yaml): its points in the target frame (m), the corners of the printed
    pattern with its quiet zone (`extent`), and the centre of that."""

    def __init__(self, path):
        d = load_yaml_file(path, 'target file')
        self.path = path
        self.type = d.get('type')
        try:
            self.cols, self.rows = int(d['cols']), int(d['rows'])
            if self.type == 'chessboard':
                s = float(d['square_size'])
                self.points = np.array([[c * s, r * s, 0.0] for r in range(self.rows) for c in range(self.cols)])
                # The printed pattern: one square beyond the inner corners, and a quiet zone of one square.
                lo, hi = -2 * s, np.array([(self.cols + 1) * s, (self.rows + 1) * s])
                self.extent = np.array([[lo, lo, 0], [hi[0], lo, 0], [hi[0], hi[1], 0], [lo, hi[1], 0]])
            elif self.type == 'apriltag_grid':
                size, spacing = float(d['tag_size']), float(d['tag_spacing'])
                pitch = size + spacing
                w, h = self.cols * pitch - spacing, self.rows * pitch - spacing
                self.points = np.array([[c * pitch + dx, r * pitch + dy, 0.0] for r in range(self.rows)
                                        for c in range(self.cols) for dx, dy in
                                        ((0, size), (size, size), (size, 0), (0, 0))])
                cell = size / 4  # two cells of tag36h11 (8 cells across the black square): its white border + margin
                self.extent = np.array([[-cell, -cell, 0], [w + cell, -cell, 0], [w + cell, h + cell, 0],
                                        [-cell, h + cell, 0]])
            else:
                raise SimulationError('%s: type: %r (expected chessboard or apriltag_grid)' % (path, self.type))
        except (KeyError, TypeError, ValueError) as e:
            raise SimulationError('%s: %s' % (path, e))
        self.centre = (self.extent[0] + self.extent[2]) / 2


class Camera(object):
    """A camera_calibration YAML file: image size, intrinsics, distortion (OpenCV's model)."""

    def __init__(self, path):
        d = load_yaml_file(path, 'camera file')
        self.path = path
        try:
            self.width, self.height = int(d['image_width']), int(d['image_height'])
            self.K = np.array(d['camera_matrix']['data'], float).reshape(3, 3)
            self.D = np.array(d['distortion_coefficients']['data'], float)
            self.model = d.get('distortion_model', 'plumb_bob')
            self.R = np.array(d.get('rectification_matrix', {'data': np.eye(3).ravel()})['data'], float)
            P = d.get('projection_matrix')
            self.P = np.array(P['data'], float) if P else np.hstack([self.K, np.zeros((3, 1))]).ravel()
        except (KeyError, TypeError, ValueError) as e:
            raise SimulationError('%s: %s' % (path, e))

    def info_arrays(self):
        """camera_info R and P as the camera file holds them."""
        return [float(x) for x in self.R], [float(x) for x in self.P]

    def project(self, camera_T_target, points):
        """Pixels of target points (distortion included, OpenCV's model), and their depths."""
        import cv2
        p = (camera_T_target[:3, :3] @ points.T).T + camera_T_target[:3, 3]
        rvec, _ = cv2.Rodrigues(camera_T_target[:3, :3])
        px, _ = cv2.projectPoints(points.reshape(-1, 1, 3), rvec, camera_T_target[:3, 3], self.K, self.D)
        return px.reshape(-1, 2), p[:, 2]

    def sees(self, camera_T_target, target, margin_px, max_obliquity_rad):
        """True when every target point and the printed pattern's corners are at least 1 cm in front of the
        camera and `margin_px` inside the image, and the line of sight to the target centre is within
        `max_obliquity_rad` of the target normal."""
        for pts in (target.points, target.extent):
            px, z = self.project(camera_T_target, pts)
            if np.any(z < 0.01) or np.any(px < margin_px) or np.any(px[:, 0] > self.width - 1 - margin_px) or \
                    np.any(px[:, 1] > self.height - 1 - margin_px):
                return False
        return obliquity(camera_T_target, target) <= max_obliquity_rad


def obliquity(camera_T_target, target):
    """Angle (rad) between the line of sight to the target centre and the target normal (0: seen face-on)."""
    centre = camera_T_target[:3, :3] @ target.centre + camera_T_target[:3, 3]
    normal = camera_T_target[:3, :3][:, 2]
    return math.acos(min(1.0, abs(normal @ centre) / np.linalg.norm(centre)))


class Scene(object):
    """The fixed part of a session: the target, its pose in the robot base and the true hand-eye transform
    (effector_T_left: the left camera in the effector frame)."""

    def __init__(self, target, base_T_target, hand_eye):
        self.target = target
        self.base_T_target = base_T_target
        self.hand_eye = hand_eye
