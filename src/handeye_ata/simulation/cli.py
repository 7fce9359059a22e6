"""simulate_bag: write a rosbag of a simulated hand-eye calibration session with known ground truth.

A stereo endoscope on a robot arm looks at the configured calibration target. The robot visits N poses and
pauses at each, as an operator would; the bag holds what the real system publishes:

  /tf, /tf_static     robot TF world -> base (static) -> effector at robot.rate_hz, stereo extrinsic (static)
  robot.pose_topic    geometry_msgs/PoseStamped of the effector in the base (dVRK 2.x: /ECM/measured_cp)
  robot.joint_topic   sensor_msgs/JointState (dVRK 2.x: /ECM/measured_js)
  camera.*_topic      sensor_msgs/Image mono8 (raw: distorted, not rectified) and sensor_msgs/CameraInfo,
                      left and right, a few pairs per pause and while moving

Profiles (config/simulation/*.yaml documents every key; each NAME.yaml there with a robot section is one): ecm
(default), a da Vinci ECM-like arm pivoting about its remote centre of motion (small rotations and translations,
as in the paper's da Vinci experiment); kuka, free 6-DoF viewpoints of a laparoscope on a KUKA-like arm (wide
motions); dvrk_real, the ecm session as a real dVRK 2.2 with setup joints publishes it (TF Cart -> ECM and
Cart -> ECM_base, measured_cp in Cart and local/measured_cp in ECM_base, gscam's topic names and one frame_id for
both channels, camera_info with the R and P of OpenCV's stereoRectify of the calibrated pair, no TF left -> right).
The reported robot pose carries a kinematic error (per pose, smooth in time), white jitter per message and an
optional constant bias. Images come from the package's renderer (render_target: lens distortion, blur, noise).

The ground truth (hand-eye transform, stereo extrinsic, target pose, the true joints of every pause) goes to a
truth file beside the bag, in the result-1 format, so that `handeye_calibrate --ground-truth TRUTH` reads it.
The pipeline never reads it.

Exit status: 0 on success (or when --reuse finds a bag made from the same inputs), 1 on bad input or a failed
render, 2 on a usage error.
"""
import argparse
import os
import shutil
import sys

from handeye_ata import runtime
from handeye_ata.runtime import package_path
from handeye_ata.simulation.bag import inputs_hash, write_bag, write_truth
from handeye_ata.simulation.session import Session
from handeye_ata.simulation.settings import (DEFAULT_PROFILE, SimulationError, load_settings, load_yaml_file,
                                             profile_names)


def find_render_target():
    try:
        return runtime.find_executable('render_target')
    except runtime.NotFound:
        exe = shutil.which('render_target')
        if not exe:
            raise SimulationError('cannot find render_target (build the package and source devel/setup.bash)')
        return exe


def parser():
    p = argparse.ArgumentParser(prog='simulate_bag', description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--out', required=True, help='the bag to write (replaced atomically)')
    p.add_argument('--truth', help='ground-truth file (default: BAG with .truth.yaml)')
    p.add_argument('--profile', choices=profile_names(), default=DEFAULT_PROFILE,
                   help='config/simulation/PROFILE.yaml: the settings to start from (default %(default)s)')
    p.add_argument('--config', action='append', default=[],
                   help='a settings file on top of the profile (keys of config/simulation/*.yaml); repeatable')
    p.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='one setting, dotted key (e.g. session.poses=6, robot.yaw_deg=12); after --config')
    p.add_argument('--poses', type=int, help='shorthand for --set session.poses=N')
    p.add_argument('--seed', type=int, help='shorthand for --set seed=N')
    p.add_argument('--target', help='shorthand for --set target.file=FILE (config/targets/*.yaml)')
    p.add_argument('--reuse', action='store_true',
                   help='keep an existing bag whose truth file records the same inputs (settings, files, renderer)')
    return p


def main(argv=None):
    try:
        args = parser().parse_args(argv)
    except runtime.NotFound as e:  # the profiles are in the package's directory
        print('simulate_bag: %s' % e, file=sys.stderr)
        return 1
    truth_path = args.truth or (args.out[:-4] if args.out.endswith('.bag') else args.out) + '.truth.yaml'
    try:
        assignments = list(args.set)
        if args.poses is not None:
            assignments.append('session.poses=%d' % args.poses)
        if args.seed is not None:
            assignments.append('seed=%d' % args.seed)
        if args.target:
            assignments.append('target.file=%s' % os.path.abspath(args.target))
        settings = load_settings(args.profile, args.config, assignments)
        seed = settings.get('seed', int)
        render_target = find_render_target()
        files = [package_path(settings.get('target.file', str)), package_path(settings.get('camera.left_file', str))]
        if settings.get('camera.right_file', str):
            files.append(package_path(settings.get('camera.right_file', str)))
        for f in files:
            if not os.path.isfile(f):
                raise SimulationError('%s: no such file' % f)
        digest = inputs_hash(settings.data, files, render_target)
        if args.reuse and os.path.isfile(args.out) and os.path.isfile(truth_path):
            try:
                old = load_yaml_file(truth_path, 'truth file').get('simulation', {}).get('inputs_sha256')
            except SimulationError:
                old = None
            if old == digest:
                print('simulate_bag: %s is up to date (same inputs); reusing it' % args.out)
                return 0
        session = Session(settings, seed)
        out_dir = os.path.dirname(os.path.abspath(args.out))
        os.makedirs(out_dir, exist_ok=True)
        images, published = write_bag(session, args.out, render_target)
        write_truth(session, truth_path, args.out, digest, images, published)
    except (SimulationError, runtime.NotFound) as e:
        print('simulate_bag: %s' % e, file=sys.stderr)
        return 1
    duration = session.end() - session.t0 + 2 * session.lead
    print('simulate_bag: %s: %d poses over %.1f s, %d %s images, robot at %.0f Hz; ground truth in %s'
          % (args.out, session.n, duration, images, 'stereo pairs of' if session.right is not None else 'mono',
             session.rate, truth_path))
    return 0
