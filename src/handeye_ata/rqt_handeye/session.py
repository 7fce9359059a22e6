"""A running handeye_calibrator as rqt_handeye sees it: finding the nodes, calling their services, and the views
derived from what they answer (no Qt here).

The GUI keeps no calibration state of its own: the samples, their files and the last result are the node's; what is
shown is derived from the node's ~status, ~list_samples and the last /compute_handeye answer, so a GUI that crashes
or is closed loses nothing, and a new one shows the same session.
"""
import math

import numpy as np

from handeye_ata.transforms import inv, log_rotation, pose_matrix, rotation_angle

STATUS_TYPE = 'handeye_ata/Status'
DEFAULT_COMPUTE_SERVICE = '/compute_handeye'

# The rejection counters of handeye_ata/Status, in the order the GUI lists them, with their plain names.
REJECTIONS = (
    ('not_finite', 'NaN or infinite value'),
    ('non_unit_quaternion', 'non-unit quaternion'),
    ('stale', 'stale (arrived after its stamp was decided)'),
    ('extrapolation', 'no robot pose after the stamp'),
    ('gap_too_large', 'robot poses too far apart'),
    ('moving', 'robot moving'),
    ('no_right_match', 'no right-camera match'),
    ('wrong_frame', 'target pose in another frame'),
    ('stereo_inconsistent', 'left and right disagree'),
    ('inconsistent', 'disagrees with its pause'),
    ('short_pause', 'pause too short'),
    ('future', 'stamped in the future'),
)


def find_calibrators(published_topics):
    """The calibrator nodes among the published topics ([[name, type], ...], rospy.get_published_topics()): each
    node whose `NODE/status` is a handeye_ata/Status, sorted."""
    return sorted(name[:-len('/status')] for name, kind in published_topics
                  if kind == STATUS_TYPE and name.endswith('/status') and len(name) > len('/status'))


def rejections(status):
    """[(plain name, count)] of the status's rejection counters that are not zero (the ones this message has)."""
    out = []
    for key, label in REJECTIONS:
        count = getattr(status, 'rejected_' + key)
        if count:
            out.append((label, count))
    return out


def robot_state(status):
    if status.robot_poses == 0:
        return 'no pose yet'
    return 'still' if status.robot_still else 'moving'


def transform_matrix(t):
    """4x4 pose of a geometry_msgs/Transform."""
    return pose_matrix([t.translation.x, t.translation.y, t.translation.z],
                       [t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w])


def anchor_T_parent(setup, base_T_effector):
    """The pose the motions are formed from (core/types.h): base_T_effector for eye_in_hand, its inverse
    (effector_T_base) for eye_on_base."""
    return inv(base_T_effector) if setup == 'eye_on_base' else base_T_effector


def sample_rows(samples):
    """One row per sample of ~list_samples: (index, stamp, rotation deg and translation mm of the robot effector
    from the previous sample, has right camera); the first sample has no previous (None)."""
    rows = []
    previous = None
    for s in samples:
        T = transform_matrix(s.robot)
        if previous is None:
            rot, trans = None, None
        else:
            rot = math.degrees(rotation_angle(previous[:3, :3].T @ T[:3, :3]))
            trans = float(np.linalg.norm(T[:3, 3] - previous[:3, 3]) * 1000.0)
        rows.append((s.index, s.stamp, rot, trans, s.has_right))
        previous = T
    return rows


def motion_axes(samples, setup, min_rotation_deg=1.0):
    """The robot motions the calibration forms from every pair of samples (i < j), B = P(j)^-1 P(i) with
    P = anchor_T_parent (Eq. 4; the node's motion diversity in ~status uses the same): [(unit rotation axis in the
    parent frame, angle deg)] of those rotating at least min_rotation_deg."""
    P = [anchor_T_parent(setup, transform_matrix(s.robot)) for s in samples]
    out = []
    for i in range(len(P)):
        for j in range(i + 1, len(P)):
            B = inv(P[j]) @ P[i]
            w = log_rotation(B[:3, :3])
            angle = float(np.linalg.norm(w))
            if math.degrees(angle) >= min_rotation_deg:
                out.append((w / angle, math.degrees(angle)))
    return out


def polar_position(axis):
    """Where a rotation axis goes on the polar plot: (azimuth rad in the x-y plane, angle from the z axis deg in
    [0, 90]). An axis and its opposite are the same axis (the motion's angle changes sign), so the lower half is
    folded onto the upper one."""
    x, y, z = (float(v) for v in axis)
    if z < 0:
        x, y, z = -x, -y, -z
    return math.atan2(y, x), math.degrees(math.atan2(math.hypot(x, y), z))


class Result(object):
    """The last /compute_handeye answer, with the samples it was computed from, so that its per-sample residuals
    stay on their samples when samples are later removed or added (matched by stamp)."""

    def __init__(self, response, samples):
        self.response = response
        stamps = {s.index: s.stamp for s in samples}
        self.residual_by_stamp = {stamps[r.index]: (r.rotation_deg, r.translation_mm)
                                  for r in response.residuals if r.index in stamps}
        self.rejected_by_stamp = {stamps[r.index]: (r.rotation_deg, r.translation_mm)
                                  for r in response.rejected if r.index in stamps}
        # A symmetric target: the reading the compute used for each sample marked symmetric (SampleInfo.symmetric).
        turned = set(getattr(response, 'turned', []))
        turned_right = set(getattr(response, 'turned_right', []))
        self.reading_by_stamp = {}
        for s in samples:
            if getattr(s, 'symmetric', False):
                text = 'turned' if s.index in turned else 'as detected'
                if s.index in turned_right:
                    text += ', right turned to match'
                self.reading_by_stamp[s.stamp] = text

    def residual(self, stamp):
        return self.residual_by_stamp.get(stamp)

    def rejected(self, stamp):
        return self.rejected_by_stamp.get(stamp)

    def reading(self, stamp):
        """'turned' (the compute used the image's other reading, the target turned by 180 deg), 'as detected', or
        None when the sample was not marked symmetric in that compute."""
        return self.reading_by_stamp.get(stamp)


def reading_cell(sample, result):
    """The samples table's reading column: '' for a target with one reading; for a symmetric target's sample, the
    reading the last compute used (Result.reading), or 'symmetric' before a compute has chosen one."""
    if not getattr(sample, 'symmetric', False):
        return ''
    chosen = result.reading(sample.stamp) if result is not None else None
    return chosen or 'symmetric'


def diagnosis_lines(mistakes):
    """The lines for the setup mistakes of a /compute_handeye answer (msg/SetupMistake.msg): each cause (and those the
    samples cannot tell from it), what shows it, and the fixes."""
    lines = []
    for m in mistakes:
        lines.append('SETUP MISTAKE: %s: %s' % (' or '.join([m.cause] + list(m.same_as)), m.summary))
        figures = ', '.join('%s %.4g -> %.4g' % (f, g, r) for f, g, r in zip(m.figures, m.given, m.reread))
        if figures:
            lines.append('  as given -> re-read: ' + figures)
        lines.extend('  fix: ' + f for f in m.fix)
    return lines


def format_result(res):
    """The lines of text the GUI shows for a /compute_handeye answer (success or not)."""
    lines = [res.message] + diagnosis_lines(getattr(res, 'diagnosis', []))
    if not res.success and not res.result_file:
        return lines
    t = res.transform
    tr, q = t.transform.translation, t.transform.rotation
    lines.append('pose of %s in %s:' % (t.child_frame_id, t.header.frame_id))
    lines.append('  translation [x, y, z] = [%.6f, %.6f, %.6f] m' % (tr.x, tr.y, tr.z))
    lines.append('  rotation [qx, qy, qz, qw] = [%.6f, %.6f, %.6f, %.6f]' % (q.x, q.y, q.z, q.w))
    if res.has_uncertainty:
        lines.append('  1-sigma rotation [%.3f, %.3f, %.3f] deg, translation [%.3f, %.3f, %.3f] mm'
                     % (tuple(res.sigma_rotation_deg) + tuple(res.sigma_translation_mm)))
    if res.stereo:
        r = res.transform_right.transform.translation
        lines.append('right camera %s: translation [%.6f, %.6f, %.6f] m'
                     % (res.transform_right.child_frame_id, r.x, r.y, r.z))
    lines.append('residual RMS %.3f deg, %.3f mm; %d samples used, %d left out by the consensus; %d motions '
                 '(%d left out)' % (res.residual_rotation_deg, res.residual_translation_mm, res.samples_used,
                                    res.samples_rejected, res.motions_used, res.motions_left_out))
    v = res.validation
    if v.scheme:
        line = 'cross-validation (Eq. 30, %s): held-out camera poses predicted within %.3f deg, %.3f mm (median), ' \
            '%.3f deg, %.3f mm (max)' % (v.scheme, v.median_rotation_deg, v.median_translation_mm, v.max_rotation_deg,
                                         v.max_translation_mm)
        if v.has_pixels:
            line += '; %.2f px median' % v.median_pixels
        lines.append(line)
    if res.verdict:
        lines.append('motions: ' + res.verdict)
    lines.extend('warning: ' + w for w in res.warnings)
    return lines


def sample_count(status):
    """The samples line of the status: how many, how many distinct poses they were taken at (revisits of a pose
    repeat its error: they add little), and the disk's lag behind memory when writing fails."""
    text = '%d' % status.samples
    distinct = getattr(status, 'distinct_poses', None)
    if distinct is not None and status.samples_in_memory > 0:
        text += ' (%d distinct pose%s)' % (distinct, '' if distinct == 1 else 's')
    if status.samples_in_memory != status.samples:
        text += ' on disk, %d in memory (%s)' % (status.samples_in_memory, status.write_error)
    return text


def format_next_pose(msg):
    """One line for a geometry_msgs/PoseStamped the node publishes on ~next_pose (the effector's pose to go to)."""
    p, q = msg.pose.position, msg.pose.orientation
    return 'next pose of the effector in %s: position [%.4f, %.4f, %.4f] m, orientation [qx, qy, qz, qw] = ' \
        '[%.4f, %.4f, %.4f, %.4f]' % (msg.header.frame_id or '?', p.x, p.y, p.z, q.x, q.y, q.z, q.w)


def guidance(status, result, next_pose=None):
    """What to do next, one line per advice: the node's next-best pose when it publishes one (~next_pose, and the
    move to it in its status), then the motion advice of its status (what it waits for, warnings about the motions)
    and the last verdict."""
    out = []
    if next_pose is not None:
        out.append(format_next_pose(next_pose))
    hint = getattr(status, 'next_pose_hint', '') if status is not None else ''
    if hint:
        line = 'move: ' + hint
        gain = getattr(status, 'next_pose_gain', 0.0)
        if gain > 0:
            line += ' (then 1-sigma rotation [%.3f, %.3f, %.3f] deg, translation [%.3f, %.3f, %.3f] mm: %.0f %% ' \
                'lower)' % (tuple(status.predicted_sigma_rotation_deg) + tuple(status.predicted_sigma_translation_mm)
                            + (100.0 * gain,))
        out.append(line)
    if status is not None:
        out.extend('the last compute found a setup mistake: ' + d for d in getattr(status, 'diagnosis', []))
        out.extend(w for w in status.waiting_for)
        if status.samples < 3:
            out.append('take at least %d more sample%s, rotating about two different axes'
                       % (3 - status.samples, '' if status.samples == 2 else 's'))
        out.extend(status.warnings)
    if result is not None and result.response.verdict:
        out.append('last verdict: ' + result.response.verdict)
    return out


class Calibrator(object):
    """The services of one calibrator node (its name, e.g. /handeye_calibrator), each call answering
    (success, message, response) and never raising: a node that is gone or busy is a message."""

    def __init__(self, node, timeout=5.0):
        self.node = node.rstrip('/')
        self.timeout = timeout

    def _call(self, name, srv_type, *args):
        import rospy
        try:
            rospy.wait_for_service(name, timeout=self.timeout)
        except rospy.ROSException:
            return False, 'service %s is not available (is %s running?)' % (name, self.node), None
        try:
            res = rospy.ServiceProxy(name, srv_type)(*args)
        except (rospy.ServiceException, rospy.ROSException) as e:
            return False, '%s failed: %s' % (name, e), None
        return bool(getattr(res, 'success', True)), getattr(res, 'message', ''), res

    def take(self):
        from std_srvs.srv import Trigger
        return self._call(self.node + '/take_sample', Trigger)

    def reset(self):
        from std_srvs.srv import Trigger
        return self._call(self.node + '/reset', Trigger)

    def remove(self, index):
        from handeye_ata.srv import RemoveSample
        return self._call(self.node + '/remove_sample', RemoveSample, int(index))

    def save_samples(self, path=''):
        from handeye_ata.srv import FileOperation
        return self._call(self.node + '/save_samples', FileOperation, path)

    def load_samples(self, path):
        from handeye_ata.srv import FileOperation
        return self._call(self.node + '/load_samples', FileOperation, path)

    def save_calibration(self, path=''):
        from handeye_ata.srv import FileOperation
        return self._call(self.node + '/save_calibration', FileOperation, path)

    def list_samples(self):
        from handeye_ata.srv import ListSamples
        ok, message, res = self._call(self.node + '/list_samples', ListSamples)
        return ok, message or ('%d samples' % len(res.samples) if res else ''), res

    def compute(self, service, method='', refine='', stereo='', force=False):
        from handeye_ata.srv import ComputeHandEye, ComputeHandEyeRequest
        return self._call(service or DEFAULT_COMPUTE_SERVICE, ComputeHandEye,
                          ComputeHandEyeRequest(method=method, refine=refine, stereo=stereo, force=force))
