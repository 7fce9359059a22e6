"""Writing a simulated session: the images (rendered by render_target), the rosbag of what the real system
publishes, the ground truth beside it, and the hash of everything the bag depends on."""
import glob
import hashlib
import math
import os
import shutil
import subprocess
import tempfile
import types

import numpy as np
import yaml

from handeye_ata.simulation.settings import SimulationError
from handeye_ata.transforms import inv, matrix_quaternion, perturb, pose_to_yaml


def render(session, stamps, workdir, render_target):
    """Renders every image with render_target (both cameras in parallel); returns {camera: [images]}."""
    return render_poses(session, [session.robot.pose(session.state_at(t)[0]) for t, _, _ in stamps], workdir,
                        render_target)


def render_poses(session, base_T_effectors, workdir, render_target, seed_offset=0):
    """The images of both cameras at the true robot poses given (render_target, the cameras in parallel); returns
    {camera: [images]}."""
    import cv2
    s = session.s
    jobs = {}
    cams = [('left', session.left, np.eye(4))]
    if session.right is not None:
        cams.append(('right', session.right, inv(session.left_T_right)))
    procs = []
    for i, (name, cam, cam_T_left) in enumerate(cams):
        poses = [pose_to_yaml(cam_T_left @ session.camera_T_target(T)) for T in base_T_effectors]
        poses_file = os.path.join(workdir, name + '_poses.yaml')
        with open(poses_file, 'w') as f:
            yaml.safe_dump({'poses': poses}, f, default_flow_style=None)
        out_dir = os.path.join(workdir, name)
        cmd = [render_target, '--camera', cam.path, '--target', session.target.path, '--poses', poses_file,
               '--out-dir', out_dir, '--blur', str(s.non_negative('camera.blur_px')),
               '--noise', str(s.non_negative('camera.noise')),
               '--supersample', str(s.positive('camera.supersample', int)),
               '--seed', str(session.seed * 100000 + i * 10000 + 1 + seed_offset)]
        log = open(os.path.join(workdir, name + '.log'), 'w+')
        procs.append((name, out_dir, subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), log))
    for name, out_dir, p, log in procs:
        if p.wait() != 0:
            log.seek(0)
            raise SimulationError('render_target failed for the %s camera: %s' % (name, log.read().strip()))
        log.close()
        images = []
        for i in range(len(base_T_effectors)):
            img = cv2.imread(os.path.join(out_dir, 'image_%04d.png' % i), cv2.IMREAD_GRAYSCALE)
            if img is None:
                raise SimulationError('render_target wrote no readable image %d for the %s camera' % (i, name))
            images.append(img)
        jobs[name] = images
    return jobs


def stereo_rectify(left, right, left_T_right):
    """camera_info R and P of both cameras as camera_calibration's cameracalibrator.py commits them: OpenCV's
    stereoRectify of the calibrated pair (zero disparity, alpha 0), raw K and D kept."""
    import cv2
    right_T_left = inv(left_T_right)  # stereoRectify takes X_right = R X_left + T
    R1, R2, P1, P2, _, _, _ = cv2.stereoRectify(left.K, left.D, right.K, right.D, (left.width, left.height),
                                                right_T_left[:3, :3], right_T_left[:3, 3].reshape(3, 1),
                                                flags=cv2.CALIB_ZERO_DISPARITY, alpha=0.0)
    return {'left': ([float(x) for x in R1.ravel()], [float(x) for x in P1.ravel()]),
            'right': ([float(x) for x in R2.ravel()], [float(x) for x in P2.ravel()])}


def transform_msg(T, parent, child, t):
    """geometry_msgs/TransformStamped of T (parent_T_child) at time t (s)."""
    import rospy
    from geometry_msgs.msg import TransformStamped
    m = TransformStamped()
    m.header.stamp, m.header.frame_id, m.child_frame_id = rospy.Time.from_sec(t), parent, child
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = T[:3, 3]
    m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z, m.transform.rotation.w = \
        matrix_quaternion(T[:3, :3])
    return m


def pose_msg(T, frame, t):
    """geometry_msgs/PoseStamped of T (the pose in `frame`) at time t (s)."""
    import rospy
    from geometry_msgs.msg import PoseStamped
    p = PoseStamped()
    p.header.stamp, p.header.frame_id = rospy.Time.from_sec(t), frame
    p.pose.position.x, p.pose.position.y, p.pose.position.z = T[:3, 3]
    p.pose.orientation.x, p.pose.orientation.y, p.pose.orientation.z, p.pose.orientation.w = \
        matrix_quaternion(T[:3, :3])
    return p


def image_msgs(img, cam, info_arrays, frame, t):
    """sensor_msgs/Image (mono8) and CameraInfo (its R and P from info_arrays) of one image at time t (s)."""
    import rospy
    from sensor_msgs.msg import CameraInfo, Image
    m = Image()
    m.header.stamp, m.header.frame_id = rospy.Time.from_sec(t), frame
    m.height, m.width = img.shape
    m.encoding, m.is_bigendian, m.step = 'mono8', 0, img.shape[1]
    m.data = img.tobytes()
    info = CameraInfo()
    info.header = m.header
    info.height, info.width = cam.height, cam.width
    info.distortion_model = cam.model
    info.D = [float(x) for x in cam.D]
    info.K = [float(x) for x in cam.K.ravel()]
    info.R, info.P = info_arrays
    return m, info


def bag_settings(session):
    """The settings write_bag uses, checked (each error names its key); a namespace of them."""
    s = session.s
    o = types.SimpleNamespace()
    o.base, o.effector = s.get('robot.base_frame', str), s.get('robot.effector_frame', str)
    o.world = s.get('robot.world_frame', str)
    o.pose_topic, o.joint_topic = s.get('robot.pose_topic', str), s.get('robot.joint_topic', str)
    o.left_frame, o.right_frame = s.get('camera.left_frame', str), s.get('camera.right_frame', str)
    latency = s.non_negative('camera.latency_s')
    # A camera whose stamps are off by a constant (a driver stamping on arrival): the image of instant t is stamped
    # t + stamp_offset and cannot be recorded before it is stamped.
    o.stamp_offset = s.optional('camera.stamp_offset_s', 0.0)
    o.record_delay = max(latency, o.stamp_offset)
    # A real dVRK with setup joints (dvrk_real.yaml): the setup joints' pose of the base in the world (Cart) on /tf
    # with the arm, the arm's TF and measured_cp in the world, local/measured_cp in the base.
    o.world_tf = s.choice('robot.world_tf', 'static', ('static', 'dynamic'))
    o.tf_parent = s.choice('robot.effector_tf_parent', 'base', ('base', 'world'))
    o.pose_frame = s.choice('robot.pose_frame', 'base', ('base', 'world'))
    o.local_topic = s.optional('robot.local_pose_topic', '', str)
    o.world_topic = s.optional('robot.world_pose_topic', '', str)
    o.world_jitter = s.optional('robot.world_jitter', np.zeros(2), length=2)
    if np.any(o.world_jitter < 0):
        raise SimulationError('%s: robot.world_jitter: must not be negative' % s.source)
    if not o.world and (o.world_tf == 'dynamic' or o.tf_parent == 'world' or o.pose_frame == 'world' or
                        o.world_topic):
        raise SimulationError('%s: robot.world_frame: needed by robot.world_tf, effector_tf_parent, pose_frame and '
                              'world_pose_topic' % s.source)
    tf_every = s.optional('robot.tf_rate_hz', session.rate)
    if not tf_every > 0 or abs(session.rate / tf_every - round(session.rate / tf_every)) > 1e-9:
        raise SimulationError('%s: robot.tf_rate_hz: must divide robot.rate_hz (%g Hz)' % (s.source, session.rate))
    o.tf_every = int(round(session.rate / tf_every))
    o.image_frame = s.optional('camera.image_frame_id', '', str)
    o.rectification = s.choice('camera.rectification', 'none', ('none', 'stereo_rectify'))
    o.world_T_base = s.get('robot.world_T_base', 'pose') if o.world else np.eye(4)
    return o


def static_messages(session, o, first):
    """The /tf_static message (world -> base when static, the stereo calibration when published), and the stereo
    calibration: the true extrinsic with its error (None without a right camera, or when neither the TF nor the
    rectification needs it); returns (messages, published_left_T_right)."""
    from tf2_msgs.msg import TFMessage
    s = session.s
    statics = []
    if o.world and o.world_tf == 'static':
        statics.append(transform_msg(o.world_T_base, o.world, o.base, first))
    published_left_T_right = None  # the stereo calibration: the true extrinsic with its error
    stereo_tf = session.right is not None and s.get('camera.stereo_tf', bool)
    if session.right is not None and (stereo_tf or o.rectification == 'stereo_rectify'):
        err = s.get('camera.stereo_tf_error', length=2)
        published_left_T_right = perturb(session.left_T_right, session.rng.normal(0, 1, 3) * math.radians(err[0]),
                                         session.rng.normal(0, 1, 3) * err[1] / 1000.0)
    if stereo_tf:
        statics.append(transform_msg(published_left_T_right, o.left_frame, o.right_frame, first))
    messages = []  # (record time, order, topic, message, latched)
    if statics:
        messages.append((first, 0, '/tf_static', TFMessage(transforms=statics), True))
    return messages, published_left_T_right


def camera_infos(session, o, published_left_T_right):
    """Each camera's camera_info R and P: as its camera file has them, or OpenCV's stereoRectify of the published
    stereo calibration."""
    infos = {'left': session.left.info_arrays(), 'right': session.right.info_arrays() if session.right else None}
    if o.rectification == 'stereo_rectify':
        if session.right is None:
            raise SimulationError('%s: camera.rectification: stereo_rectify needs camera.right_file' % session.s.source)
        infos = stereo_rectify(session.left, session.right, published_left_T_right)
    return infos


def robot_messages(session, o, first):
    """Robot: TF (every tf_every-th stamp), measured_cp, measured_js at the same stamps, recorded 1 ms after."""
    import rospy
    from sensor_msgs.msg import JointState
    from tf2_msgs.msg import TFMessage
    messages = []
    count = int(math.floor((session.end() + session.lead - first) * session.rate)) + 1
    for i in range(count):
        t = first + i / session.rate
        state, error = session.state_at(t)
        T, joints = session.robot.reported(state, error)
        # The base in the world as the setup joints report it (their potentiometers' noise), and the arm through it.
        W = o.world_T_base
        if np.any(o.world_jitter > 0):
            W = perturb(o.world_T_base, session.rng.normal(0, 1, 3) * math.radians(o.world_jitter[0]),
                        session.rng.normal(0, 1, 3) * o.world_jitter[1] / 1000.0)
        if i % o.tf_every == 0:
            tfs = [transform_msg(W @ T, o.world, o.effector, t) if o.tf_parent == 'world'
                   else transform_msg(T, o.base, o.effector, t)]
            if o.world_tf == 'dynamic':
                tfs.append(transform_msg(W, o.world, o.base, t))
            messages.append((t + 0.001, 1, '/tf', TFMessage(transforms=tfs), False))
        if o.pose_topic:
            p = pose_msg(W @ T, o.world, t) if o.pose_frame == 'world' else pose_msg(T, o.base, t)
            messages.append((t + 0.001, 2, o.pose_topic, p, False))
        if o.local_topic:
            messages.append((t + 0.001, 2, o.local_topic, pose_msg(T, o.base, t), False))
        if o.world_topic:
            messages.append((t + 0.001, 2, o.world_topic, pose_msg(W, o.world, t), False))
        if o.joint_topic and joints is not None:
            js = JointState()
            js.header.stamp = rospy.Time.from_sec(t)
            js.name = list(session.robot.joint_names)
            js.position = [float(x) for x in joints]
            messages.append((t + 0.001, 3, o.joint_topic, js, False))
    return messages


def render_images(session, stamps, render_target):
    """The images at the image stamps, rendered in a temporary directory removed afterwards; {camera: [images]}."""
    workdir = tempfile.mkdtemp(prefix='simulate_bag_')
    try:
        return render(session, stamps, workdir, render_target)
    finally:
        shutil.rmtree(workdir, ignore_errors=True)


def camera_messages(session, o, stamps, images, infos):
    """The images and their camera_info, each camera on its topics, stamped late by the stamp offset and recorded
    after the record delay."""
    s = session.s
    messages = []
    cams = [('left', session.left, o.image_frame or o.left_frame)]
    if session.right is not None:
        cams.append(('right', session.right, o.image_frame or o.right_frame))
    for i, (t, _, _) in enumerate(stamps):
        for order, (name, cam, frame) in enumerate(cams):
            m, info = image_msgs(images[name][i], cam, infos[name], frame, t + o.stamp_offset)
            # camera_info 1 ms ahead of its image, so that a detector has the camera model when the first image
            # comes (messages on different topics race in a live system).
            messages.append((t + o.record_delay - 0.001, 10 + order, s.get('camera.%s_info_topic' % name, str), info,
                             False))
            messages.append((t + o.record_delay, 20 + order, s.get('camera.%s_image_topic' % name, str), m, False))
    return messages


def write_bag(session, path, render_target):
    """Writes the session's bag (atomically: a temporary file renamed); returns the number of images per camera
    and the stereo extrinsic as published on /tf_static (None when none is)."""
    import rosbag
    import rospy

    o = bag_settings(session)
    first = session.t0 - session.lead
    messages, published_left_T_right = static_messages(session, o, first)
    infos = camera_infos(session, o, published_left_T_right)
    messages += robot_messages(session, o, first)
    stamps = session.image_stamps()
    images = render_images(session, stamps, render_target)
    messages += camera_messages(session, o, stamps, images, infos)

    messages.sort(key=lambda m: (m[0], m[1]))
    tmp = path + '.tmp'
    with rosbag.Bag(tmp, 'w') as bag:
        for t, _, topic, msg, latched in messages:
            # Latched topics (/tf_static) are replayed latched, as rosbag record keeps them.
            header = {'topic': topic, 'type': msg._type, 'md5sum': msg._md5sum, 'message_definition': msg._full_text,
                      'latching': '1'} if latched else None
            bag.write(topic, msg, rospy.Time.from_sec(t), connection_header=header)
    os.replace(tmp, path)
    return len(stamps), published_left_T_right


def write_truth(session, path, bag_path, inputs_hash, images, published_left_T_right):
    """Writes the ground truth in the result-1 format with a `simulation` block (atomically)."""
    s = session.s
    base, effector = s.get('robot.base_frame', str), s.get('robot.effector_frame', str)
    left_frame, right_frame = s.get('camera.left_frame', str), s.get('camera.right_frame', str)
    truth = {
        'format': 'handeye_ata/result-1',
        'setup': 'eye_in_hand',
        'parent_frame': effector,
        'child_frame': left_frame,
        'transform': pose_to_yaml(session.hand_eye),
        'method': 'ground_truth',
        'target': {'frame': base, 'pose': pose_to_yaml(session.base_T_target)},
    }
    if session.right is not None:
        truth['child_frame_right'] = right_frame
        truth['transform_right'] = pose_to_yaml(session.hand_eye @ session.left_T_right)
        truth['stereo_extrinsic'] = {'source': 'ground truth', 'pose': pose_to_yaml(session.left_T_right)}
    pauses = []
    for k in range(session.n):
        start = session.pause_start(k)
        entry = {'start': float('%.6f' % start), 'end': float('%.6f' % (start + session.pause)),
                 'robot': pose_to_yaml(session.robot.pose(session.states[k]))}
        entry.update(session.robot.pause_truth(session.states[k]))
        pauses.append(entry)
    sim = {
        'note': 'ground truth of simulate_bag: never read by the calibration pipeline',
        'bag': os.path.abspath(bag_path),
        'inputs_sha256': inputs_hash,
        'seed': session.seed,
        'robot_model': session.model,
        'target_file': session.target.path,
        'images': images,
        'camera_stamp_offset_s': s.optional('camera.stamp_offset_s', 0.0),
        'pauses': pauses,
    }
    sim.update(session.robot.truth())
    if published_left_T_right is not None:
        sim['published_left_T_right'] = pose_to_yaml(published_left_T_right)
    # Where the bag's data are (for tools that replay it; not ground truth).
    sim['topics'] = {k: s.get(k, str) for k in ('robot.pose_topic', 'robot.joint_topic', 'camera.left_image_topic',
                                                'camera.left_info_topic', 'camera.right_image_topic',
                                                'camera.right_info_topic')}
    for k in ('robot.local_pose_topic', 'robot.world_pose_topic'):
        sim['topics'][k] = s.optional(k, '', str)
    sim['frames'] = {'world': s.get('robot.world_frame', str), 'base': base, 'effector': effector,
                     'left': left_frame, 'right': right_frame if session.right is not None else '',
                     'image_frame_id': s.optional('camera.image_frame_id', '', str),
                     'pose_topic_frame': s.get('robot.world_frame', str)
                     if s.optional('robot.pose_frame', 'base', str) == 'world' else base}
    truth['simulation'] = sim
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        f.write('# Ground truth of a simulated session (simulate_bag). handeye_calibrate --ground-truth reads it.\n')
        yaml.safe_dump(truth, f, default_flow_style=None, sort_keys=False)
    os.replace(tmp, path)


def simulator_sources():
    """The Python files the simulation is made of (this package and the pose maths it uses)."""
    here = os.path.dirname(os.path.realpath(__file__))
    return sorted(glob.glob(os.path.join(here, '*.py'))) + [os.path.join(os.path.dirname(here), 'transforms.py')]


def inputs_hash(settings_data, files, render_target):
    """What the bag depends on: the settings, the simulator's code, the target and camera files, the renderer."""
    h = hashlib.sha256()
    h.update(yaml.safe_dump(settings_data, sort_keys=True).encode())
    for path in simulator_sources() + [render_target] + files:
        with open(path, 'rb') as f:
            h.update(hashlib.sha256(f.read()).digest())
    return h.hexdigest()
