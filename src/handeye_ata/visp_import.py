"""handeye_import_visp: a ViSP hand-eye data folder as this package's inputs.

ViSP's hand-eye apps (visp-acquire-franka-calib-data, visp-acquire-universal-robots-calib-data) save, per
robot pose N, an image PREFIXimage-N.png and the robot's pose PREFIXpose_rPe_N.yaml (the end-effector in the
robot's reference frame: a 6 x 1 matrix, translation in metres then the rotation as theta-u in radians), with
the camera's intrinsics in a vpXmlParserCamera file (PREFIXcamera.xml). This writes, into --out-dir:

  camera.yaml   the intrinsics in ROS camera_calibration format (plumb_bob: ViSP's kud is the k1 of its
                undistorted-to-distorted radial model, the others 0)
  poses.yaml    the images with the robot pose of each, for `detect_target --poses` (then handeye_calibrate)

Usage:
  handeye_import_visp DIR --setup eye_in_hand --out-dir OUT
  detect_target --camera OUT/camera.yaml --target TARGET.yaml --poses OUT/poses.yaml --samples-out S.yaml
  handeye_calibrate --samples S.yaml

Exit status: 0 on success, 1 on a folder or file that cannot be read, 2 on a usage error.
"""
import argparse
import glob
import math
import os
import re
import sys
import xml.etree.ElementTree as ET

import yaml

from handeye_ata.transforms import matrix_quaternion, rotvec_matrix

IMAGE_EXTENSIONS = ('.png', '.jpg', '.jpeg', '.pgm', '.ppm', '.bmp')
SETUPS = ('eye_in_hand', 'eye_on_base')


class VispFileError(Exception):
    """A ViSP file that is missing or does not hold what ViSP writes there."""


def theta_u_to_quaternion(theta_u):
    """[qx, qy, qz, qw] of the rotation by |theta_u| about theta_u's direction (ViSP's theta-u is a rotation
    vector)."""
    return [float(v) for v in matrix_quaternion(rotvec_matrix(theta_u))]


def read_pose(path):
    """The translation and theta-u of a ViSP pose file (rows: 6, cols: 1, data: [[tx], [ty], ...])."""
    try:
        with open(path) as f:
            node = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise VispFileError('%s: cannot be read as YAML: %s' % (path, e))
    data = node.get('data') if isinstance(node, dict) else None
    try:
        values = [float(row[0] if isinstance(row, list) else row) for row in data]
    except (TypeError, ValueError, IndexError):
        values = []
    if len(values) != 6 or not all(math.isfinite(v) for v in values):
        raise VispFileError('%s: `data` must hold 6 finite numbers (tx, ty, tz in m, then theta-u in rad)' % path)
    return values[:3], values[3:]


def read_camera(path):
    """Width, height, fx, fy, cx, cy and k1 of a vpXmlParserCamera file (the model with distortion if present)."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        raise VispFileError('%s: cannot be read as XML: %s' % (path, e))
    camera = root.find('camera')
    if camera is None:
        raise VispFileError('%s: no <camera> element' % path)
    models = camera.findall('model')
    with_distortion = [m for m in models if (m.findtext('type') or '').strip() == 'perspectiveProjWithDistortion']
    model = (with_distortion or models or [None])[0]
    if model is None:
        raise VispFileError('%s: no <model> in <camera>' % path)

    def number(parent, tag, default=None):
        text = parent.findtext(tag)
        if text is None:
            if default is None:
                raise VispFileError('%s: <%s> is missing' % (path, tag))
            return default
        try:
            return float(text)
        except ValueError:
            raise VispFileError('%s: <%s> is not a number: %r' % (path, tag, text))

    width, height = int(number(camera, 'image_width')), int(number(camera, 'image_height'))
    fx, fy, cx, cy = (number(model, k) for k in ('px', 'py', 'u0', 'v0'))
    k1 = number(model, 'kud', 0.0) if model in with_distortion else 0.0
    if width <= 0 or height <= 0 or fx <= 0 or fy <= 0:
        raise VispFileError('%s: image size and px, py must be positive' % path)
    return width, height, fx, fy, cx, cy, k1


def find_samples(folder):
    """(index, pose file, image file) per robot pose, in index order, and the files' common prefix."""
    found = []
    for pose in glob.glob(os.path.join(folder, '*pose_rPe_*.yaml')):
        m = re.match(r'^(.*)pose_rPe_(\d+)\.yaml$', os.path.basename(pose))
        if not m:
            continue
        prefix, index = m.group(1), int(m.group(2))
        images = [os.path.join(folder, '%simage-%d%s' % (prefix, index, ext)) for ext in IMAGE_EXTENSIONS]
        image = next((i for i in images if os.path.isfile(i)), None)
        if image is None:
            raise VispFileError('%s: no image %simage-%d.png (or .jpg, .pgm, ...) beside it' % (pose, prefix, index))
        found.append((index, pose, image, prefix))
    if not found:
        raise VispFileError('%s: no ViSP robot pose files (*pose_rPe_N.yaml) in it' % folder)
    prefixes = sorted({f[3] for f in found})
    if len(prefixes) > 1:
        names = ', '.join(repr(p) for p in prefixes)
        raise VispFileError('%s: pose files of several recordings (prefixes %s): keep one per folder' % (folder, names))
    found.sort()
    return [(i, p, im) for i, p, im, _ in found], prefixes[0]


def write_atomically(path, text):
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        f.write(text)
    os.replace(tmp, path)


def camera_yaml(width, height, fx, fy, cx, cy, k1):
    return yaml.safe_dump({
        'image_width': width, 'image_height': height, 'camera_name': 'visp_camera',
        'camera_matrix': {'rows': 3, 'cols': 3, 'data': [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0]},
        'distortion_model': 'plumb_bob',
        'distortion_coefficients': {'rows': 1, 'cols': 5, 'data': [k1, 0.0, 0.0, 0.0, 0.0]},
        'rectification_matrix': {'rows': 3, 'cols': 3, 'data': [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]},
        'projection_matrix': {'rows': 3, 'cols': 4, 'data': [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0]},
    }, default_flow_style=None, sort_keys=False)


def poses_yaml(samples, setup, source):
    lines = ['# Robot poses of the images of the ViSP hand-eye data in %s (handeye_import_visp).' % source,
             '# robot = pose of the end-effector in the robot base (ViSP rPe), metres, [qx, qy, qz, qw].',
             'setup: %s' % setup,
             'frames: {robot_base: base, robot_effector: effector, camera: camera, target: target}',
             'samples:']
    for _, pose, image in samples:
        t, theta_u = read_pose(pose)
        q = theta_u_to_quaternion(theta_u)
        lines.append('  - image: %s' % yaml.safe_dump(os.path.abspath(image), default_style='"').strip())
        lines.append('    robot: {translation: [%s], rotation: [%s]}' %
                     (', '.join(repr(v) for v in t), ', '.join(repr(v) for v in q)))
    return '\n'.join(lines) + '\n'


def import_folder(folder, setup, out_dir):
    """Writes out_dir/camera.yaml and out_dir/poses.yaml; returns the number of samples."""
    if not os.path.isdir(folder):
        raise VispFileError('%s: not a folder' % folder)
    samples, prefix = find_samples(folder)
    camera_file = os.path.join(folder, prefix + 'camera.xml')
    if not os.path.isfile(camera_file):
        xmls = sorted(glob.glob(os.path.join(folder, '*.xml')))
        if len(xmls) != 1:
            raise VispFileError('%s: no %scamera.xml (vpXmlParserCamera intrinsics) with the poses' % (folder, prefix))
        camera_file = xmls[0]
    camera = camera_yaml(*read_camera(camera_file))
    poses = poses_yaml(samples, setup, os.path.abspath(folder))
    os.makedirs(out_dir, exist_ok=True)
    write_atomically(os.path.join(out_dir, 'camera.yaml'), camera)
    write_atomically(os.path.join(out_dir, 'poses.yaml'), poses)
    return len(samples)


def main(argv=None):
    parser = argparse.ArgumentParser(prog='handeye_import_visp', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('folder', help='the ViSP data folder (PREFIXpose_rPe_N.yaml, PREFIXimage-N.png, '
                        'PREFIXcamera.xml)')
    parser.add_argument('--setup', required=True, choices=SETUPS,
                        help='eye_in_hand (camera on the effector) or eye_on_base (camera fixed, target on '
                        'the effector; ViSP: eye-to-hand)')
    parser.add_argument('--out-dir', required=True, help='where camera.yaml and poses.yaml go (created)')
    args = parser.parse_args(argv)
    try:
        n = import_folder(args.folder, args.setup, args.out_dir)
    except (VispFileError, OSError) as e:
        print('handeye_import_visp: %s' % e, file=sys.stderr)
        return 1
    print('handeye_import_visp: %d robot poses with their images written to %s (camera.yaml, poses.yaml)' %
          (n, args.out_dir))
    return 0
