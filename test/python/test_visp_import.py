"""handeye_import_visp: ViSP's hand-eye files (theta-u poses, vpXmlParserCamera intrinsics) as a camera file and
an image poses file, and clear errors for folders that are not ViSP's."""
import math
import os

import numpy as np
import pytest
import yaml

from handeye_ata import visp_import
from handeye_ata.transforms import quaternion_matrix, rotvec_matrix

CAMERA_XML = """<?xml version="1.0"?>
<root>
  <camera>
    <name>Camera</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <model>
      <type>perspectiveProjWithoutDistortion</type>
      <px>600</px><py>601</py><u0>320</u0><v0>240</v0>
    </model>
    <model>
      <type>perspectiveProjWithDistortion</type>
      <px>607.5</px><py>607.25</py><u0>323.5</u0><v0>243.25</v0>
      <kud>-0.125</kud><kdu>0.13</kdu>
    </model>
  </camera>
</root>
"""


def write_visp_folder(folder, poses, prefix='franka_'):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, prefix + 'camera.xml'), 'w') as f:
        f.write(CAMERA_XML)
    for n, values in poses.items():
        with open(os.path.join(folder, '%spose_rPe_%d.yaml' % (prefix, n)), 'w') as f:
            f.write('rows: 6\ncols: 1\ndata:\n' + ''.join('  - [%r]\n' % v for v in values))
        with open(os.path.join(folder, '%simage-%d.png' % (prefix, n)), 'wb') as f:
            f.write(b'not read by the import')


POSES = {2: [0.335091, -0.0321497, 0.30857, -3.01226, 0.0236777, -0.451343],
         1: [0.1, 0.2, 0.3, 0.4, -0.5, 0.6],
         10: [-0.2, 0.0, 0.5, 0.0, 0.0, 0.0]}


def test_poses_and_intrinsics_carry_over(tmp_path):
    src, out = str(tmp_path / 'visp'), str(tmp_path / 'out')
    write_visp_folder(src, POSES)
    assert visp_import.main([src, '--setup', 'eye_in_hand', '--out-dir', out]) == 0
    with open(os.path.join(out, 'poses.yaml')) as f:
        poses = yaml.safe_load(f)
    assert poses['setup'] == 'eye_in_hand'
    samples = poses['samples']
    assert [os.path.basename(s['image']) for s in samples] == ['franka_image-1.png', 'franka_image-2.png',
                                                               'franka_image-10.png']
    for s, n in zip(samples, (1, 2, 10)):
        assert os.path.isfile(s['image'])
        assert s['robot']['translation'] == pytest.approx(POSES[n][:3], abs=1e-15)
        q = s['robot']['rotation']
        assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
        assert np.abs(quaternion_matrix(q) - rotvec_matrix(POSES[n][3:])).max() < 1e-12
    with open(os.path.join(out, 'camera.yaml')) as f:
        camera = yaml.safe_load(f)
    # The model with distortion, its kud as plumb_bob's k1.
    assert (camera['image_width'], camera['image_height']) == (640, 480)
    assert camera['camera_matrix']['data'] == [607.5, 0.0, 323.5, 0.0, 607.25, 243.25, 0.0, 0.0, 1.0]
    assert camera['distortion_coefficients']['data'] == [-0.125, 0.0, 0.0, 0.0, 0.0]
    assert camera['projection_matrix']['data'][:3] == [607.5, 0.0, 323.5]


def test_theta_u_is_a_rotation_vector():
    # A quarter turn about z, and no turn.
    h = math.sqrt(0.5)
    assert visp_import.theta_u_to_quaternion([0.0, 0.0, math.pi / 2]) == pytest.approx([0.0, 0.0, h, h], abs=1e-15)
    assert visp_import.theta_u_to_quaternion([0.0, 0.0, 0.0]) == pytest.approx([0.0, 0.0, 0.0, 1.0], abs=1e-15)


def test_folders_that_are_not_visp_data_name_the_problem(tmp_path, capsys):
    out = str(tmp_path / 'out')
    empty = str(tmp_path / 'empty')
    os.makedirs(empty)
    assert visp_import.main([empty, '--setup', 'eye_on_base', '--out-dir', out]) == 1
    assert 'no ViSP robot pose files' in capsys.readouterr().err

    no_image = str(tmp_path / 'no_image')
    write_visp_folder(no_image, {1: POSES[1]})
    os.remove(os.path.join(no_image, 'franka_image-1.png'))
    assert visp_import.main([no_image, '--setup', 'eye_on_base', '--out-dir', out]) == 1
    assert 'franka_pose_rPe_1.yaml: no image franka_image-1.png' in capsys.readouterr().err

    short = str(tmp_path / 'short')
    write_visp_folder(short, {1: POSES[1][:5]})
    assert visp_import.main([short, '--setup', 'eye_on_base', '--out-dir', out]) == 1
    assert 'must hold 6 finite numbers' in capsys.readouterr().err

    bad_xml = str(tmp_path / 'bad_xml')
    write_visp_folder(bad_xml, {1: POSES[1]})
    with open(os.path.join(bad_xml, 'franka_camera.xml'), 'w') as f:
        f.write('<root><camera><image_width>640</image_width></camera></root>')
    assert visp_import.main([bad_xml, '--setup', 'eye_on_base', '--out-dir', out]) == 1
    assert 'no <model>' in capsys.readouterr().err
    assert not os.path.exists(os.path.join(out, 'poses.yaml'))  # nothing half-written

    with pytest.raises(SystemExit) as e:
        visp_import.main([empty, '--out-dir', out])  # --setup is required
    assert e.value.code == 2
