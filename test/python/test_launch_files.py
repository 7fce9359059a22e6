"""Every launch file documents every argument a user can give: `roslaunch --ros-args FILE` lists each <arg> that has a
default or is required (not the internal ones with a value), and none of them as undocumented. And target_detector's
settings can be given through target_detector.launch and dvrk_ecm.launch, the arguments winning over the parameter file
only when given (`roslaunch --dump-params`)."""
import glob
import os
import subprocess
import xml.etree.ElementTree as ET

import pytest
import yaml

from handeye_ata import runtime

LAUNCH_FILES = sorted(glob.glob(os.path.join(runtime.package_dir(), 'launch', '*.launch')))


def test_there_are_launch_files():
    assert len(LAUNCH_FILES) >= 7


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=os.path.basename)
def test_every_argument_has_a_doc(path):
    out = subprocess.run(['roslaunch', '--ros-args', path], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         timeout=120)
    text = out.stdout.decode()
    assert out.returncode == 0, text
    listed = {}
    for line in text.splitlines():
        if line.startswith('  '):
            name_part, doc = line.strip().split(': ', 1)
            listed[name_part.split(' (default ')[0]] = doc
    user_args = {a.get('name') for a in ET.parse(path).getroot().findall('arg') if a.get('value') is None}
    assert user_args, path
    assert set(listed) == user_args, text
    undocumented = sorted(name for name, doc in listed.items() if doc == 'undocumented' or not doc.strip())
    assert not undocumented, '%s: no doc for %s' % (os.path.basename(path), ', '.join(undocumented))


# ---- target_detector's settings through the launch files ----
# Each key of config/target_detector.yaml is an argument of target_detector.launch (detection.KEY: KEY,
# stereo_check.KEY: stereo_check_KEY) and of dvrk_ecm.launch, which passes it on; an argument given wins over the
# parameter file, one not given leaves the file's value. dvrk_ecm.launch sets stereo and the stereo frames itself (the
# calibrator's frames), and has no mono camera.
DETECTOR_LAUNCHES = {'target_detector.launch': ('config', set()),
                     'dvrk_ecm.launch': ('detector_config', {'stereo', 'camera_file', 'camera_frame',
                                                             'left_camera_frame', 'right_camera_frame'})}


def launch_path(name):
    return os.path.join(runtime.package_dir(), 'launch', name)


def detector_settings():
    """{parameter name under the node: the shipped default} of every setting config/target_detector.yaml holds, with
    target_file and image_transport (documented there, not set)."""
    with open(os.path.join(runtime.package_dir(), 'config', 'target_detector.yaml')) as f:
        config = yaml.safe_load(f)
    settings = {'target_file': '', 'image_transport': 'raw'}
    for key, value in config.items():
        if isinstance(value, dict) and key in ('detection', 'stereo_check'):
            for sub, default in value.items():
                settings['%s/%s' % (key, sub)] = default
        else:
            settings[key] = value
    return settings


def argument(param):
    """The launch argument of a parameter: detection/KEY -> KEY, stereo_check/KEY -> stereo_check_KEY."""
    section, _, key = param.rpartition('/')
    return key if section in ('', 'detection') else 'stereo_check_' + key


def other_value(param, default, k):
    """A value of the parameter's type unlike the default (k = 1, 2 give two different ones)."""
    if param == 'stereo_check/left_T_right':
        return {'translation': [0.001 * k, 0.002, 0.003], 'rotation': [0.0, 0.0, 0.0, 1.0]}
    if isinstance(default, bool):
        return not default if k == 1 else default
    if isinstance(default, int):
        return default + 10 * k
    if isinstance(default, float):
        return default + 0.25 * k
    return '/x/%s_%d' % (param.replace('/', '_'), k)


def as_argument(value):
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, dict):
        return '{translation: %s, rotation: %s}' % (value['translation'], value['rotation'])
    return str(value)


def dump_params(launch, args):
    out = subprocess.run(['roslaunch', '--dump-params', launch_path(launch)] +
                         ['%s:=%s' % kv for kv in sorted(args.items())],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=120)
    assert out.returncode == 0, out.stdout.decode()
    flat = yaml.safe_load(out.stdout.decode())
    params = {}
    for name, value in flat.items():
        if name.startswith('/target_detector/'):
            params[name[len('/target_detector/'):]] = value
    for leaf in ('translation', 'rotation'):  # the pose's two lists, dumped as leaves
        key = 'stereo_check/left_T_right/' + leaf
        if key in params:
            params.setdefault('stereo_check/left_T_right', {})[leaf] = params.pop(key)
    return params


def user_config(tmp_path, k):
    """A parameter file of the user's with every setting unlike the shipped default."""
    values = {p: other_value(p, d, k) for p, d in detector_settings().items()}
    nested = {}
    for param, value in values.items():
        section, _, key = param.rpartition('/')
        (nested.setdefault(section, {}) if section else nested)[key] = value
    path = tmp_path / ('user_%d.yaml' % k)
    path.write_text(yaml.safe_dump(nested))
    return str(path), values


def assert_same(param, got, want):
    if isinstance(want, float):
        assert got == pytest.approx(want), param
    else:
        assert got == want, param


@pytest.mark.parametrize('launch', sorted(DETECTOR_LAUNCHES))
def test_every_detector_setting_has_an_argument(launch):
    _, fixed = DETECTOR_LAUNCHES[launch]
    root = ET.parse(launch_path(launch)).getroot()
    args = {a.get('name'): a.get('default') for a in root.findall('arg')}
    for param in detector_settings():
        if param in fixed:
            continue
        assert argument(param) in args, '%s: no argument for %s' % (launch, param)
        assert args[argument(param)] == '', '%s: %s has a default: it would override the file' % (launch, param)


@pytest.mark.parametrize('launch', sorted(DETECTOR_LAUNCHES))
def test_the_parameter_file_holds_where_no_argument_is_given(launch, tmp_path):
    config_arg, fixed = DETECTOR_LAUNCHES[launch]
    path, values = user_config(tmp_path, 1)
    params = dump_params(launch, {config_arg: path})
    for param, value in values.items():
        if param not in fixed:
            assert_same(param, params.get(param), value)
    if launch == 'dvrk_ecm.launch':
        assert params['stereo'] is True
        assert params['left_camera_frame'] == 'jhu_daVinci_left_optical'


@pytest.mark.parametrize('launch', sorted(DETECTOR_LAUNCHES))
def test_given_arguments_win_over_the_parameter_file(launch, tmp_path):
    config_arg, fixed = DETECTOR_LAUNCHES[launch]
    path, _ = user_config(tmp_path, 1)
    given = {p: other_value(p, d, 2) for p, d in detector_settings().items() if p not in fixed}
    args = {argument(p): as_argument(v) for p, v in given.items()}
    args[config_arg] = path
    params = dump_params(launch, args)
    for param, value in given.items():
        assert_same(param, params.get(param), value)


@pytest.mark.parametrize('launch, default', [('target_detector.launch', 'chessboard_9x6.yaml'),
                                             ('dvrk_ecm.launch', 'chessboard_9x6_2.5mm.yaml')])
def test_the_launch_files_target_when_neither_names_one(launch, default):
    params = dump_params(launch, {})
    assert os.path.basename(params['target_file']) == default
    # The shipped file's other settings, as they are.
    for param, value in detector_settings().items():
        if param not in ('target_file', 'image_transport') and param not in DETECTOR_LAUNCHES[launch][1]:
            assert_same(param, params.get(param), value)
