"""handeye_ata.runtime: the package's files and executables as ROS finds them, and free ports."""
import os
import signal
import socket
import subprocess
import sys
import time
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


def test_stop_process_stops_politely_then_kills():
    polite = subprocess.Popen(['sleep', '30'], start_new_session=True)
    started = time.time()
    runtime.stop_process(polite, timeout=10)
    assert polite.returncode == -signal.SIGINT and time.time() - started < 5
    # A child that ignores SIGINT is killed, with its process group, after the timeout.
    stubborn = subprocess.Popen([sys.executable, '-c', 'import signal, time; signal.signal(signal.SIGINT, '
                                 'signal.SIG_IGN); print(flush=True); time.sleep(30)'], stdout=subprocess.PIPE,
                                start_new_session=True)
    stubborn.stdout.readline()  # its handler is in place
    runtime.stop_process(stubborn, timeout=0.5)
    assert stubborn.returncode == -signal.SIGKILL
    runtime.stop_process(stubborn)  # has exited: nothing to do
    runtime.stop_process(None)


def test_sigterm_interrupts_after_interrupt_on_signals():
    saved = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    try:
        runtime.interrupt_on_signals()
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)
    finally:
        signal.signal(signal.SIGINT, saved[0])
        signal.signal(signal.SIGTERM, saved[1])
