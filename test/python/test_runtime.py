"""handeye_ata.runtime: the package's files and executables as ROS finds them, and free ports."""
import os
import socket
import xml.etree.ElementTree as ET

import pytest

from handeye_ata import runtime


def test_the_package_directory_is_the_package():
    d = runtime.package_dir()
    assert ET.parse(os.path.join(d, 'package.xml')).getroot().findtext('name') == 'handeye_ata'
    assert os.path.isfile(os.path.join(d, 'launch', 'demo.launch'))


def test_package_path_resolves_relative_paths_only():
    expected = os.path.join(runtime.package_dir(), 'config/calibration.yaml')
    assert runtime.package_path('config/calibration.yaml') == expected
    assert runtime.package_path('/abs/file.yaml') == '/abs/file.yaml'
    assert runtime.package_path('') == ''


def test_find_executable_finds_built_tools_and_names_missing_ones():
    exe = runtime.find_executable('render_target')
    assert os.path.isfile(exe) and os.access(exe, os.X_OK)
    with pytest.raises(runtime.NotFound, match='no_such_tool'):
        runtime.find_executable('no_such_tool')


def test_free_port_can_be_listened_on():
    port = runtime.free_port()
    assert 0 < port < 65536
    with socket.socket() as s:
        s.bind(('localhost', port))
        s.listen(1)


def test_the_generated_messages_live_in_the_same_python_package():
    # catkin_python_setup and generate_messages share the name handeye_ata: both halves must import.
    import handeye_ata.transforms  # noqa: F401 (the source half)
    from handeye_ata.msg import Status
    from handeye_ata.srv import ComputeHandEye
    assert Status._type == 'handeye_ata/Status' and ComputeHandEye._type == 'handeye_ata/ComputeHandEye'
