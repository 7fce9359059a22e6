"""handeye_ata.simulation.bag: the image stamps and record times of a written bag (camera.latency_s is a record
delay, camera.stamp_offset_s a wrong stamp)."""
import pytest

from handeye_ata import runtime
from handeye_ata.simulation.bag import write_bag
from handeye_ata.simulation.session import Session


def image_times(path, topic):
    import rosbag
    with rosbag.Bag(path) as bag:
        return [(m.header.stamp.to_sec(), t.to_sec()) for _, m, t in bag.read_messages(topics=[topic])]


@pytest.mark.parametrize('offset', [0.0, 0.06])
def test_images_are_stamped_late_by_the_stamp_offset_and_recorded_after_it(ecm_settings, tmp_path, offset):
    settings = ecm_settings('session.poses=3', 'camera.right_file=', 'camera.supersample=1', 'camera.latency_s=0.03',
                            'camera.stamp_offset_s=%g' % offset)
    session = Session(settings, 1)
    path = str(tmp_path / 'session.bag')
    write_bag(session, path, runtime.find_executable('render_target'))
    captured = [t for t, _, _ in session.image_stamps()]
    times = image_times(path, settings.get('camera.left_image_topic', str))
    assert len(times) == len(captured)
    for t, (stamp, record) in zip(captured, times):
        assert stamp == pytest.approx(t + offset, abs=1e-6)
        assert record == pytest.approx(t + max(0.03, offset), abs=1e-6)
