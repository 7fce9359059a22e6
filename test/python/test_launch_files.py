"""Every launch file documents every argument a user can give: `roslaunch --ros-args FILE` lists each <arg> that has a
default or is required (not the internal ones with a value), and none of them as undocumented."""
import glob
import os
import subprocess
import xml.etree.ElementTree as ET

import pytest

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
