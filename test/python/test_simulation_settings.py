"""handeye_ata.simulation.settings: profiles, settings files, --set, typed access with the key in every error."""
import os

import numpy as np
import pytest

from handeye_ata import runtime
from handeye_ata.simulation import settings as st
from handeye_ata.simulation.settings import SimulationError


def test_profiles_are_the_files_with_a_robot_section():
    names = st.profile_names()
    assert 'ecm' in names and 'kuka' in names
    assert 'endoscope_left' not in names and 'endoscope_right' not in names


def test_a_new_profile_file_is_a_profile(tmp_path, monkeypatch):
    d = tmp_path / 'config' / 'simulation'
    d.mkdir(parents=True)
    (d / 'mine.yaml').write_text('seed: 4\nrobot: {model: ecm, yaw_deg: 3.0}\n')
    (d / 'lens.yaml').write_text('image_width: 640\n')
    monkeypatch.setattr(runtime, 'package_dir', lambda: str(tmp_path))
    assert st.profile_names() == ['mine']
    s = st.load_settings('mine')
    assert s.get('robot.yaw_deg') == 3.0 and s.get('seed', int) == 4
    with pytest.raises(SimulationError, match='profile ecm: no such profile'):
        st.load_settings('ecm')


def test_set_overrides_one_key_and_replaces_a_pose_whole(ecm_settings):
    s = ecm_settings('robot.yaw_deg=12', 'hand_eye={translation: [0, 0, 0.1], rotation: [0, 0, 0, 1]}')
    assert s.get('robot.yaw_deg') == 12.0
    assert s.get('robot.pitch_deg') == 10.0  # its neighbours stay
    np.testing.assert_allclose(s.get('hand_eye', 'pose')[:3, 3], [0, 0, 0.1])
    assert '--set robot.yaw_deg=12' in s.source


def test_unknown_keys_are_errors_naming_the_key(tmp_path, ecm_settings):
    with pytest.raises(SimulationError, match='unknown key robot.yaw'):
        ecm_settings('robot.yaw=3')
    extra = tmp_path / 'extra.yaml'
    extra.write_text('camera:\n  margin: 3\n')
    with pytest.raises(SimulationError, match='%s: unknown key camera.margin' % extra):
        st.load_settings('ecm', [str(extra)])
    with pytest.raises(SimulationError, match='expected KEY=VALUE'):
        ecm_settings('seed')


def test_a_key_of_another_profile_is_known(ecm_settings):
    # The cartesian model's keys (kuka.yaml) may be set on top of ecm.yaml: every profile's keys are known.
    assert ecm_settings('robot.view_cone_deg=20').get('robot.view_cone_deg') == 20.0


def test_typed_access_names_the_key_and_the_problem(ecm_settings):
    with pytest.raises(SimulationError, match='robot.yaw_deg: could not convert'):
        ecm_settings('robot.yaw_deg=abc').get('robot.yaw_deg')
    with pytest.raises(SimulationError, match='robot.yaw_deg: not finite'):
        ecm_settings('robot.yaw_deg=.nan').get('robot.yaw_deg')
    with pytest.raises(SimulationError, match='robot.insertion_mm: expected 2 numbers'):
        ecm_settings('robot.insertion_mm=[1, 2, 3]').get('robot.insertion_mm', length=2)
    with pytest.raises(SimulationError, match='camera.stereo_tf: expected true or false'):
        ecm_settings('camera.stereo_tf=1').get('camera.stereo_tf', bool)
    with pytest.raises(SimulationError, match='session.poses: must be positive'):
        ecm_settings('session.poses=0').positive('session.poses', int)
    with pytest.raises(SimulationError, match='camera.noise: must not be negative'):
        ecm_settings('camera.noise=-1').non_negative('camera.noise')
    with pytest.raises(SimulationError, match='hand_eye: quaternion'):
        ecm_settings('hand_eye={translation: [0, 0, 0], rotation: [0, 0, 0, 2]}').get('hand_eye', 'pose')
    with pytest.raises(SimulationError, match='nothing.here: missing'):
        ecm_settings().get('nothing.here')


def test_unreadable_files_are_named(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('a: [1, 2\n')
    with pytest.raises(SimulationError, match='settings file %s: invalid YAML' % bad):
        st.load_settings('ecm', [str(bad)])
    with pytest.raises(SimulationError, match='cannot read'):
        st.load_settings('ecm', [os.path.join(str(tmp_path), 'missing.yaml')])
