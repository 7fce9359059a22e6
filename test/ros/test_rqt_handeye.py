#!/usr/bin/python3
"""rqt_handeye under Xvfb on a live session: a calibrator in manual mode on a synthetic bag (make_test_bag, the robot
pausing at 8 poses), the plugin's widget drives it through its own code: takes a sample at each pause, computes,
removes a sample, saves and loads the samples, saves the calibration, resets; what it shows is checked against the
node's own answers (its status, ~list_samples, the compute answer) and the truth. A second widget on the same node
shows the same session (the GUI holds no state), and the rqt plugin class wraps the same widget."""
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from handeye_test_utils import LaunchProcess, NodeProcess, find_exe, from_msg, from_yaml, load_yaml, run  # noqa
from handeye_test_utils import stop_process, wait_for  # noqa
from handeye_test_utils import pose_error as error  # noqa

from handeye_ata.runtime import start_xvfb  # noqa: E402
from handeye_ata.srv import ComputeHandEye, ListSamples  # noqa: E402
from handeye_ata.transforms import matrix_quaternion, rotation_angle  # noqa: E402

NODE = '/handeye_calibrator'
POSES = 8


class RqtHandeye(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node('test_rqt_handeye')
        cls.dir = tempfile.mkdtemp(prefix='handeye_rqt_')
        cls.xvfb, display = start_xvfb('1400x900', os.path.join(cls.dir, 'xvfb.log'))
        os.environ['DISPLAY'] = display
        cls.bag = os.path.join(cls.dir, 'session.bag')
        cls.truth = os.path.join(cls.dir, 'truth.yaml')
        code, out = run([find_exe('make_test_bag'), '--out', cls.bag, '--truth', cls.truth, '--poses', str(POSES),
                         '--seed', '5', '--pause', '2.5', '--move', '1.0'])
        assert code == 0, out
        cls.params = {'setup': 'eye_in_hand', 'robot_base_frame': 'base', 'robot_effector_frame': 'tool',
                      'camera_frame': 'camera', 'target_frame': 'target', 'robot_source': 'tf',
                      'target_source': 'topic', 'target_pose_topic': '/target_pose', 'mode': 'manual',
                      'status_rate_hz': 10.0, 'take_timeout_s': 3.0,
                      # easy_handeye's layout: the compute service under the node; the GUI finds it in ~status.
                      'compute_service': '~compute_handeye',
                      'samples_file': os.path.join(cls.dir, 'node', 'samples.yaml'),
                      'result_file': os.path.join(cls.dir, 'node', 'result.yaml')}
        cls.node = NodeProcess('handeye_calibrator', 'handeye_calibrator', cls.params, cls.dir)
        rospy.wait_for_service(NODE + '/list_samples', timeout=30)

        from python_qt_binding.QtWidgets import QApplication
        from handeye_ata.rqt_handeye.headless import process_until
        from handeye_ata.rqt_handeye.widget import SessionWidget
        cls.app = QApplication.instance() or QApplication(['test_rqt_handeye'])
        cls.until = staticmethod(lambda predicate, timeout, what: process_until(cls.app, predicate, timeout, what))
        cls.widget = SessionWidget(node=NODE)
        cls.widget.resize(1400, 900)
        cls.widget.show()
        cls.until(lambda: cls.widget.status is not None, 20, 'the widget to show the node status')

        # The session: the bag plays with its clock while the widget takes one sample per pause.
        cls.play = subprocess.Popen(['rosbag', 'play', '--clock', '-q', '-d', '1', cls.bag], stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT)
        cls.takes = []
        while cls.play.poll() is None and len([t for t in cls.takes if t[0]]) < POSES:
            cls.until(lambda: cls.widget.take(), 10, 'the take button to be free')
            cls.until(lambda: not cls.widget.busy(), 15, 'the take to finish')
            ok = not cls.widget.last_message.startswith('take failed')
            cls.takes.append((ok, cls.widget.last_message))
            if ok:  # the next sample comes from the next pause
                cls.until(lambda: cls.play.poll() is not None or not cls.widget.status.robot_still, 15,
                          'the robot to move on')
        cls.play.wait(60)
        cls.taken = [m for ok, m in cls.takes if ok]
        cls.until(lambda: len(cls.widget.samples) == len(cls.taken) and not cls.widget.busy(), 10,
                  'the table to list every sample taken')

    @classmethod
    def tearDownClass(cls):
        cls.widget.shutdown()
        cls.widget.close()
        cls.node.kill()
        stop_process(cls.xvfb, timeout=10)
        shutil.rmtree(cls.dir, ignore_errors=True)

    def listed(self):
        return rospy.ServiceProxy(NODE + '/list_samples', ListSamples)().samples

    def test_01_take_gives_one_sample_per_pause_and_the_table_lists_the_nodes_samples(self):
        print('takes: %s' % self.takes)
        self.assertGreaterEqual(len(self.taken), 5, self.takes)
        self.assertLessEqual(len(self.taken), POSES)
        for k, message in enumerate(self.taken):
            self.assertIn('sample %d taken' % k, message)
        samples = self.listed()
        self.assertEqual(len(samples), len(self.taken))
        w = self.widget
        self.assertEqual(w.table.rowCount(), len(samples))
        for row, s in enumerate(samples):
            self.assertEqual(w.table.item(row, 0).text(), str(s.index))
            self.assertEqual(w.table.item(row, 1).text(), '%.3f' % s.stamp)
            if row == 0:
                self.assertEqual(w.table.item(row, 2).text(), '')
                continue
            # The robot's motion from the previous sample, from the node's poses by the test's own maths.
            a, b = from_msg(samples[row - 1].robot), from_msg(s.robot)
            self.assertEqual(w.table.item(row, 2).text(),
                             '%.2f' % math.degrees(rotation_angle(a[:3, :3].T @ b[:3, :3])))
            self.assertEqual(w.table.item(row, 3).text(),
                             '%.2f' % (1000.0 * sum((b[i, 3] - a[i, 3]) ** 2 for i in range(3)) ** 0.5))
            self.assertGreater(float(w.table.item(row, 2).text()), 1.0)  # one sample per pause, not two

    def test_02_the_session_panel_shows_the_nodes_status(self):
        w = self.widget
        s = self.until(lambda: w.status.samples == len(self.taken) and w.status, 5, 'the status')
        # Every pause of the bag is at another pose: as many distinct poses as samples, the label says both.
        self.assertEqual(s.distinct_poses, s.samples)
        self.until(lambda: w.status_labels['samples'].text() == '%d (%d distinct poses)' % (s.samples, s.samples), 5,
                   'the samples label')
        self.assertEqual(w.status_labels['mode'].text(), 'manual')
        self.assertIn('%d robot poses' % w.status.robot_poses, w.status_labels['inputs'].text())
        self.assertIn('%d valid pairs' % w.status.valid_pairs, w.status_labels['inputs'].text())
        # The robot moves between pauses: the observations then are rejected as moving, and shown so.
        self.assertGreater(w.status.rejected_moving, 0)
        self.assertIn('robot moving %d' % w.status.rejected_moving, w.status_labels['rejected'].text())
        self.assertIn('axis spread %.1f deg' % w.status.axis_spread_deg, w.status_labels['diversity'].text())
        self.assertIn('ms from the nearest robot pose', w.status_labels['skew'].text())
        # The polar plot has a dot per motion between two samples (all pairs rotate more than 1 deg here), the
        # largest being the node's own largest rotation: the same motions as the node's diagnostics.
        n = len(self.taken)
        self.assertEqual(len(w.axes_plot.points), n * (n - 1) // 2)
        self.assertAlmostEqual(max(p[2] for p in w.axes_plot.points), w.status.max_rotation_deg, places=6)
        for azimuth, from_z, angle in w.axes_plot.points:
            self.assertTrue(0.0 <= from_z <= 90.0)
        # The compute choices: the node's defaults first, then the methods it has.
        self.assertEqual(w.status.method, 'ata')
        self.assertEqual(w.method_combo.itemText(0), 'node default (ata)')
        self.assertEqual([w.method_combo.itemText(i) for i in range(1, w.method_combo.count())],
                         list(w.status.methods))
        self.assertIn('tsai', w.status.methods)
        self.assertEqual(w.refine_combo.itemText(0), 'node default (%s)' % w.status.refine)
        self.assertEqual(w.stereo_combo.itemText(0), 'node default (%s)' % w.status.stereo)
        self.assertEqual(w.status.compute_service, NODE + '/compute_handeye')

    def test_03_compute_shows_the_result_its_uncertainty_and_the_residuals(self):
        w = self.widget
        w.buttons['compute'].click()  # the button, with the node's defaults chosen
        self.assertTrue(w.busy())
        self.until(lambda: w.result is not None and not w.busy(), 120, 'the compute answer')
        res = w.result.response
        self.assertTrue(res.success, res.message)
        truth = load_yaml(self.truth)
        rot, trans = error(from_msg(res.transform.transform), from_yaml(truth['transform']))
        print('GUI compute vs truth: %.4f deg, %.4f mm (%d samples)' % (rot, trans, res.samples_used))
        self.assertLess(rot, 0.2)
        self.assertLess(trans, 1.5)
        text = w.result_text.toPlainText()
        t = res.transform.transform.translation
        self.assertIn('pose of camera in tool:', text)
        self.assertIn('[%.6f, %.6f, %.6f] m' % (t.x, t.y, t.z), text)
        self.assertTrue(res.has_uncertainty)
        self.assertIn('1-sigma rotation [%.3f, %.3f, %.3f] deg' % tuple(res.sigma_rotation_deg), text)
        self.assertIn('motions: ' + res.verdict, text)
        self.assertTrue(res.validation.scheme, 'the node answers with its Eq. 30 cross-validation')
        self.assertIn('cross-validation (Eq. 30, %s)' % res.validation.scheme, text)
        v = res.validation
        self.assertIn('%.3f deg, %.3f mm (median)' % (v.median_rotation_deg, v.median_translation_mm), text)
        self.assertEqual(len(res.validation.predictions), res.samples_used)
        # The residual columns and bars hold the answer's residuals, sample by sample.
        by_index = {r.index: r for r in res.residuals}
        for row in range(w.table.rowCount()):
            index = int(w.table.item(row, 0).text())
            if index in by_index:
                self.assertEqual(w.table.item(row, 4).text(), '%.4f' % by_index[index].rotation_deg)
                self.assertEqual(w.table.item(row, 5).text(), '%.4f' % by_index[index].translation_mm)
                self.assertEqual(w.table.item(row, 7).text(), 'used')
            self.assertEqual(w.table.item(row, 6).text(), '')  # one reading: the bag's target is not symmetric
        self.assertEqual(len(w.bars.bars), len(res.residuals) + len(res.rejected))
        self.assertEqual(sorted((b[0], round(b[1], 9)) for b in w.bars.bars if not b[3]),
                         sorted((r.index, round(r.rotation_deg, 9)) for r in res.residuals))
        self.assertIn('last verdict: ' + res.verdict, w.guidance_label.text())
        # The same samples computed directly, on the service the node names, give the same answer; there is no
        # /compute_handeye beside it.
        with self.assertRaises(rospy.ROSException):
            rospy.wait_for_service('/compute_handeye', timeout=0.5)
        direct = rospy.ServiceProxy(NODE + '/compute_handeye', ComputeHandEye)()
        rot, trans = error(from_msg(direct.transform.transform), from_msg(res.transform.transform))
        self.assertLess(rot, 1e-9)
        self.assertLess(trans, 1e-9)

    def test_04_files_through_the_widget(self):
        w = self.widget
        result_path = os.path.join(self.dir, 'saved', 'result.yaml')
        self.assertTrue(w.save_calibration(result_path))
        self.until(lambda: not w.busy(), 20, 'save calibration')
        self.assertIn('result written to ' + result_path, w.last_message)
        saved = load_yaml(result_path)
        self.assertEqual(saved['format'], 'handeye_ata/result-1')
        rot, trans = error(from_yaml(saved['transform']), from_msg(w.result.response.transform.transform))
        self.assertLess(rot, 1e-6)
        samples_path = os.path.join(self.dir, 'saved', 'samples.yaml')
        self.assertTrue(w.save_samples(samples_path))
        self.until(lambda: not w.busy(), 20, 'save samples')
        self.assertIn('%d samples written to %s' % (len(self.taken), samples_path), w.last_message)
        self.assertEqual(len(load_yaml(samples_path)['samples']), len(self.taken))

    def test_05_remove_keeps_each_residual_on_its_sample(self):
        w = self.widget
        before = {w.table.item(r, 1).text(): w.table.item(r, 4).text() for r in range(w.table.rowCount())}
        self.assertTrue(w.remove(0))
        self.until(lambda: not w.busy() and len(w.samples) == len(self.taken) - 1, 20, 'the removal to show')
        self.assertEqual(len(self.listed()), len(self.taken) - 1)
        self.assertEqual(w.table.rowCount(), len(self.taken) - 1)
        for r in range(w.table.rowCount()):
            self.assertEqual(w.table.item(r, 0).text(), str(r))
            self.assertEqual(w.table.item(r, 4).text(), before[w.table.item(r, 1).text()])

    def test_06_a_new_widget_shows_the_same_session_and_the_plugin_wraps_it(self):
        from handeye_ata.rqt_handeye.plugin import HandEyePlugin
        from handeye_ata.rqt_handeye.widget import SessionWidget
        other = SessionWidget(node=NODE)
        try:
            self.until(lambda: other.status is not None and len(other.samples) == len(self.listed()), 20,
                       'a second widget to list the session')
            for r in range(other.table.rowCount()):
                self.assertEqual(other.table.item(r, 1).text(), self.widget.table.item(r, 1).text())
        finally:
            other.shutdown()
            other.close()

        from python_qt_binding.QtCore import QObject

        class Context(QObject):
            """The three calls of rqt's PluginContext (a QObject, the plugin's parent) the plugin makes."""
            def __init__(self):
                super(Context, self).__init__()
                self.widgets = []

            def argv(self):
                return ['--node', NODE]

            def serial_number(self):
                return 2

            def add_widget(self, widget):
                self.widgets.append(widget)

        context = Context()
        plugin = HandEyePlugin(context)
        try:
            self.assertEqual(context.widgets, [plugin.widget()])
            self.assertTrue(plugin.widget().windowTitle().endswith('(2)'))
            self.until(lambda: plugin.widget().status is not None, 20, "the plugin's widget to show the status")
            self.assertEqual(plugin.widget().calibrator.node, NODE)
        finally:
            plugin.shutdown_plugin()
            plugin.widget().close()

    def test_07_load_and_reset_through_the_widget(self):
        w = self.widget
        samples_path = os.path.join(self.dir, 'saved', 'samples.yaml')
        self.assertTrue(w.load_samples(samples_path))
        self.until(lambda: not w.busy() and len(w.samples) == len(self.taken), 20, 'the loaded samples')
        self.assertIn('loaded %d samples' % len(self.taken), w.last_message)
        self.assertTrue(w.reset())
        self.until(lambda: not w.busy() and len(w.samples) == 0, 20, 'the reset')
        self.assertEqual(w.table.rowCount(), 0)
        self.assertEqual(len(self.listed()), 0)
        self.until(lambda: w.status.samples == 0, 10, 'the status after the reset')
        self.assertIn('take at least 3 more samples', w.guidance_label.text())

    def test_08_a_method_chosen_in_the_gui_is_the_one_computed(self):
        w = self.widget
        samples_path = os.path.join(self.dir, 'saved', 'samples.yaml')
        self.assertTrue(w.load_samples(samples_path))
        self.until(lambda: not w.busy() and len(w.samples) == len(self.taken), 20, 'the loaded samples')
        w.method_combo.setCurrentIndex(w.method_combo.findText('tsai'))
        w.refine_combo.setCurrentIndex(w.refine_combo.findText('none'))
        previous = w.result
        w.buttons['compute'].click()
        self.until(lambda: w.result is not previous and not w.busy(), 120, 'the compute answer')
        self.assertTrue(w.result.response.success, w.result.response.message)
        self.assertIn('tsai + none', w.result.response.message)
        self.assertFalse(w.result.response.has_uncertainty)  # no refinement, no covariance
        self.assertNotIn('1-sigma', w.result_text.toPlainText())

    def test_09_the_next_pose_the_node_publishes_is_shown_first(self):
        from geometry_msgs.msg import PoseStamped
        w = self.widget
        self.assertNotIn('next pose', w.guidance_label.text())
        pub = rospy.Publisher(NODE + '/next_pose', PoseStamped, queue_size=1, latch=True)
        pose = PoseStamped()
        pose.header.frame_id = 'base'
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = 0.1, -0.2, 0.35
        pose.pose.orientation.w = 1.0
        pub.publish(pose)
        try:
            self.until(lambda: w.guidance_label.text().startswith(
                'next pose of the effector in base: position [0.1000, -0.2000, 0.3500] m'), 20,
                'the next pose in the guidance panel')
        finally:
            pub.unregister()

    def test_10_a_take_without_data_says_why(self):
        w = self.widget
        self.assertTrue(w.take())
        self.until(lambda: not w.busy(), 20, 'the take to fail')
        self.assertIn('take failed: no valid pair within', w.last_message)

    def test_11_calibrate_launch_gui_true_starts_the_program_on_its_node(self):
        """calibrate.launch gui:=true: a second calibrator (easy_handeye's names) and rqt_handeye, the program, on
        it: the program's node subscribes to that calibrator's status and next pose."""
        import rosgraph
        launch = LaunchProcess('calibrate.launch', {'gui': 'true', 'namespace_prefix': 'gui_check',
                                                    'eye_on_hand': 'true', 'output': 'log'}, self.dir, 'gui_launch')
        master = rosgraph.Master('/test_rqt_handeye')

        def subscribers(topic):
            _, subs, _ = master.getSystemState()
            return [n for t, nodes in subs if t == topic for n in nodes]
        try:
            wait_for(lambda: any(n.startswith('/rqt_handeye') for n in subscribers('/gui_check_eye_on_hand/status')),
                     60, 'rqt_handeye to follow /gui_check_eye_on_hand')
            gui = [n for n in subscribers('/gui_check_eye_on_hand/status') if n.startswith('/rqt_handeye')]
            self.assertEqual(len(gui), 1)
            # Its subscriptions register one by one: the next pose's may come a moment after the status's.
            wait_for(lambda: gui[0] in subscribers('/gui_check_eye_on_hand/next_pose'), 30,
                     'rqt_handeye to subscribe to /gui_check_eye_on_hand/next_pose')
            self.assertIn(gui[0], subscribers('/gui_check_eye_on_hand/next_pose'))
            self.assertIsNone(launch.proc.poll())
            # The node selector lists both calibrators and stays on the one it follows.
            w = self.widget
            status = ['/gui_check_eye_on_hand/status', 'handeye_ata/Status']
            wait_for(lambda: status in rospy.get_published_topics(), 30, 'the second calibrator to publish its status')
            w.refresh_nodes()
            self.until(lambda: w.node_combo.findText('/gui_check_eye_on_hand') >= 0, 20, 'the selector to list both')
            self.assertGreaterEqual(w.node_combo.findText(NODE), 0)
            self.assertEqual(w.node_combo.currentText(), NODE)
            self.assertEqual(w.calibrator.node, NODE)
            # A widget on the second calibrator says when that node goes silent, and keeps what it showed.
            from handeye_ata.rqt_handeye.widget import SessionWidget
            other = SessionWidget(node='/gui_check_eye_on_hand')
            try:
                self.until(lambda: other.connection_label.text() == '/gui_check_eye_on_hand: live', 20,
                           'the second widget to be live')
                launch.kill()
                self.until(lambda: 'no status for' in other.connection_label.text(), 20, 'the silence to show')
                self.assertIsNotNone(other.status)
                self.assertEqual(other.status_labels['samples'].text(), '0')
            finally:
                other.shutdown()
                other.close()
        finally:
            launch.kill()

    def test_12_residuals_of_a_sample_the_compute_adds_are_shown_on_it(self):
        """A compute in auto mode closes the pause still open and calibrates with its sample too: the table must show
        the samples of the answer, each with its residual. Here the sample set changes while the compute runs (the
        saved samples, one more than the node holds, loaded just before the calibration)."""
        w = self.widget
        samples_path = os.path.join(self.dir, 'saved', 'samples.yaml')
        self.assertTrue(w.load_samples(samples_path))
        self.until(lambda: not w.busy() and len(w.samples) == len(self.taken), 20, 'the loaded samples')
        self.assertTrue(w.remove(len(self.taken) - 1))
        self.until(lambda: not w.busy() and len(w.samples) == len(self.taken) - 1, 20, 'the removal')
        calibrator = w.calibrator
        compute = calibrator.compute

        def compute_with_one_more(*args, **kwargs):
            calibrator.load_samples(samples_path)
            return compute(*args, **kwargs)
        calibrator.compute = compute_with_one_more
        try:
            w.method_combo.setCurrentIndex(0)
            w.refine_combo.setCurrentIndex(0)
            previous = w.result
            w.buttons['compute'].click()
            self.until(lambda: w.result is not previous and not w.busy(), 120, 'the compute answer')
        finally:
            calibrator.compute = compute
        res = w.result.response
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.samples_used + len(res.rejected), len(self.taken))
        self.until(lambda: w.table.rowCount() == len(self.taken), 20, 'the table to list the computed samples')
        shown = [w.table.item(r, 7).text() for r in range(w.table.rowCount())]
        self.assertNotIn('not in the last compute', shown)
        self.assertEqual(len(w.bars.bars), len(self.taken))

    def test_13_the_reading_of_each_symmetric_sample_is_shown_after_a_compute(self):
        """The session's samples as a symmetric target would give them: each marked with the half turn about the
        target's normal (`symmetric` in the samples file), samples 1 and 3 read the other way (camera * turn). Loaded,
        the table marks every sample symmetric; computed, it shows the two turned back and the others as detected,
        as the answer's `turned` says, and the result is the one of the true readings."""
        import yaml
        w = self.widget
        samples = load_yaml(os.path.join(self.dir, 'saved', 'samples.yaml'))
        turn = {'translation': [0.0, 0.0, 0.0], 'rotation': [0.0, 0.0, 1.0, 0.0]}
        for i, s in enumerate(samples['samples']):
            s['symmetric'] = turn
            if i in (1, 3):
                C = from_yaml(s['camera']) @ from_yaml(turn)
                s['camera'] = {'translation': [float(v) for v in C[:3, 3]],
                               'rotation': [float(v) for v in matrix_quaternion(C[:3, :3])]}
        path = os.path.join(self.dir, 'saved', 'symmetric.yaml')
        with open(path, 'w') as f:
            yaml.safe_dump(samples, f)
        n = len(samples['samples'])
        self.assertTrue(w.load_samples(path))
        self.until(lambda: not w.busy() and len(w.samples) == n and all(s.symmetric for s in w.samples), 20,
                   'the symmetric samples')
        self.assertEqual(w.table.horizontalHeaderItem(6).text(), 'reading')
        self.assertEqual([w.table.item(r, 6).text() for r in range(n)], ['symmetric'] * n)
        previous = w.result
        w.buttons['compute'].click()
        self.until(lambda: w.result is not previous and not w.busy(), 120, 'the compute answer')
        res = w.result.response
        self.assertTrue(res.success, res.message)
        self.assertEqual(res.symmetric_samples, n)
        self.assertEqual(list(res.turned), [1, 3])
        self.assertEqual([w.table.item(r, 6).text() for r in range(n)],
                         ['turned' if r in (1, 3) else 'as detected' for r in range(n)])
        self.assertIn('symmetric target: %d of %d samples' % (n, n), w.result_text.toPlainText())
        rot, trans = error(from_msg(res.transform.transform), from_yaml(load_yaml(self.truth)['transform']))
        self.assertLess(rot, 0.2)
        self.assertLess(trans, 1.5)


if __name__ == '__main__':
    rostest.rosrun('handeye_ata', 'rqt_handeye', RqtHandeye)
