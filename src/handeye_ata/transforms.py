"""Rigid transforms as 4x4 numpy matrices: a_T_b is the pose of frame b in frame a (metres, radians).

Quaternions are [qx, qy, qz, qw], as in the package's files and in geometry_msgs.
"""
import math

import numpy as np


def rotvec_matrix(v):
    """Rotation matrix of a rotation vector (axis times angle, rad): Rodrigues' formula."""
    v = np.asarray(v, float)
    angle = np.linalg.norm(v)
    if angle < 1e-12:
        return np.eye(3)
    k = v / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def rot(axis, angle):
    """Rotation by `angle` rad about `axis` (any length but zero)."""
    return rotvec_matrix(np.asarray(axis, float) / np.linalg.norm(axis) * angle)


def make_T(R=None, t=None):
    """4x4 transform of a rotation matrix and a translation (identity where omitted)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def inv(T):
    """Inverse of a rigid transform (exact: transposed rotation)."""
    R, t = T[:3, :3], T[:3, 3]
    return make_T(R.T, -R.T @ t)


def quaternion_matrix(q):
    """Rotation matrix of a unit quaternion [qx, qy, qz, qw]."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_quaternion(R):
    """[qx, qy, qz, qw] with qw >= 0 (Shepperd's method: stable for every rotation)."""
    tr = np.trace(R)
    i = int(np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]]))
    if i == 0:
        s = 2 * math.sqrt(1 + tr)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
    elif i == 1:
        s = 2 * math.sqrt(1 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif i == 2:
        s = 2 * math.sqrt(1 - R[0, 0] + R[1, 1] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2 * math.sqrt(1 - R[0, 0] - R[1, 1] + R[2, 2])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4, (R[1, 0] - R[0, 1]) / s]
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def pose_matrix(translation, rotation):
    """4x4 pose of a translation [x, y, z] and a unit quaternion [qx, qy, qz, qw]."""
    return make_T(quaternion_matrix(rotation), translation)


def is_pose(node):
    """True for a file's pose mapping {translation: [x, y, z], rotation: [qx, qy, qz, qw]}."""
    return isinstance(node, dict) and set(node) == {'translation', 'rotation'}


def pose_from_yaml(node):
    """4x4 pose of a file's {translation, rotation}; ValueError when it is not one (the quaternion's norm must be
    1 within 1e-3; it is normalised)."""
    if not is_pose(node):
        raise ValueError('expected {translation: [x, y, z], rotation: [qx, qy, qz, qw]}')
    t = [float(x) for x in node['translation']]
    q = np.array([float(x) for x in node['rotation']])
    if len(t) != 3 or len(q) != 4:
        raise ValueError('expected 3 translation and 4 rotation numbers')
    if abs(np.linalg.norm(q) - 1) > 1e-3:
        raise ValueError('quaternion [qx, qy, qz, qw] norm %.6f is not 1' % np.linalg.norm(q))
    return pose_matrix(t, q / np.linalg.norm(q))


def pose_to_yaml(T):
    """A file's {translation, rotation} of a 4x4 pose, 9 decimals."""
    return {'translation': [float('%.9f' % x) for x in T[:3, 3]],
            'rotation': [float('%.9f' % x) for x in matrix_quaternion(T[:3, :3])]}


def rotation_angle(R):
    """Angle of a rotation matrix in [0, pi] (atan2 of sine and cosine: accurate near 0 and pi alike)."""
    s = np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
    return math.atan2(s, (np.trace(R) - 1) / 2)


def log_rotation(R):
    """Rotation vector of a rotation matrix (the inverse of rotvec_matrix)."""
    angle = rotation_angle(R)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return w / 2
    if math.pi - angle < 1e-6:  # the skew part vanishes: the axis is the eigenvector of eigenvalue 1
        vals, vecs = np.linalg.eigh((R + R.T) / 2)
        return vecs[:, np.argmax(vals)] * angle
    return w * angle / (2 * math.sin(angle))


def interpolate(A, B, s):
    """Pose a fraction s of the way from A to B: slerp on the rotation, lerp on the translation."""
    R = A[:3, :3] @ rotvec_matrix(s * log_rotation(A[:3, :3].T @ B[:3, :3]))
    return make_T(R, (1 - s) * A[:3, 3] + s * B[:3, 3])


def perturb(T, rot_rad, trans_m):
    """T * exp([rotation vector, translation]): noise right-multiplied (Eq. 26 of the paper)."""
    return T @ make_T(rotvec_matrix(rot_rad), trans_m)


def pose_error(A, B):
    """Rotation (deg) and translation (mm) between two poses (Eqs. 27-29 of the paper)."""
    return math.degrees(rotation_angle(A[:3, :3].T @ B[:3, :3])), np.linalg.norm(A[:3, 3] - B[:3, 3]) * 1000.0
