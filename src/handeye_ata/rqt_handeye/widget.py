"""rqt_handeye's widget: the calibration session of a running handeye_calibrator at a glance, and its actions.

Everything goes through the node: its ~status topic (samples, rejections, motion diversity, pairing skew, stereo
extrinsic source, warnings), ~list_samples, ~take_sample, ~remove_sample, ~reset, ~save_samples, ~load_samples,
~save_calibration and its compute service. Service calls run on worker threads (a ~take_sample waits for the next
valid pair, a compute can take seconds), their answers come back to the GUI thread as Qt signals.
"""
import threading
import time

from python_qt_binding.QtCore import Qt, QTimer, Signal
from python_qt_binding.QtWidgets import (QAbstractItemView, QCheckBox, QComboBox, QFileDialog, QFormLayout,
                                         QGridLayout, QGroupBox, QHBoxLayout, QHeaderView, QLabel, QLineEdit,
                                         QMessageBox, QPlainTextEdit, QPushButton, QSplitter, QTableWidget,
                                         QTableWidgetItem, QVBoxLayout, QWidget)

from handeye_ata.rqt_handeye import session
from handeye_ata.rqt_handeye.plots import AxesPlot, ResidualBars

# The samples table: short headers, their meaning in the header's tooltip.
COLUMNS = (('#', "the sample's index in the node's list"),
           ('stamp (s)', 'the camera stamp (stereo: both cameras saw the target)'),
           ('motion (deg)', 'rotation of the robot effector from the previous sample'),
           ('motion (mm)', 'translation of the robot effector from the previous sample'),
           ('residual (deg)', 'rotation residual after the last compute'),
           ('residual (mm)', 'translation residual after the last compute'),
           ('reading', 'symmetric target (looks the same turned by 180 deg): the reading of the image the last compute '
            'used, as detected or turned; "symmetric" until a compute chooses; empty for a target with one reading'),
           ('consensus', 'used by the last compute, or left out by its consensus step (red)'))
# Seconds without a ~status (wall time) before the node is said to be silent: the node publishes at
# status_rate_hz (2 Hz by default) and whenever a sample is taken.
SILENT_AFTER_S = 3.0
DEFAULT_METHODS = ('ata', 'idq', 'tsai', 'park', 'daniilidis')
DEFAULT_REFINEMENTS = ('auto', 'none', 'motion', 'pose', 'reprojection')
STEREO_MODES = ('auto', 'on', 'off')


def _fmt(value, digits):
    return '' if value is None else '%.*f' % (digits, value)


class SessionWidget(QWidget):
    # Emitted from ROS and worker threads, handled on the GUI thread.
    status_received = Signal(object)
    next_pose_received = Signal(object)
    call_done = Signal(str, object)  # action name, (success, message, response)
    nodes_found = Signal(object)     # [node names]

    def __init__(self, node='', parent=None, timeout=5.0):
        super(SessionWidget, self).__init__(parent)
        self.setObjectName('HandEyeSessionWidget')
        self.setWindowTitle('Hand-eye calibration (handeye_ata)')
        self.timeout = timeout
        self.calibrator = None
        self.status = None          # the node's last ~status
        self.samples = []           # the node's samples as last listed (~list_samples)
        self.result = None          # the last compute answer (session.Result), shown until the next
        self.next_pose = None       # the node's last ~next_pose (geometry_msgs/PoseStamped), when it publishes one
        self.last_message = ''
        self._status_time = None    # wall time of the last ~status
        self._subscriber = None
        self._next_pose_subscriber = None
        self._pending = set()       # actions in flight
        self._relist = False        # the samples changed while a listing was in flight
        self._build()
        self.status_received.connect(self._on_status)
        self.next_pose_received.connect(self._on_next_pose)
        self.call_done.connect(self._on_call_done)
        self.nodes_found.connect(self._on_nodes_found)
        self._watchdog = QTimer(self)
        self._watchdog.timeout.connect(self._check_alive)
        self._watchdog.start(500)
        self.refresh_nodes(select=node)

    # ---- layout ------------------------------------------------------------------------------------------

    def _build(self):
        top = QHBoxLayout()
        top.addWidget(QLabel('Calibrator node:'))
        self.node_combo = QComboBox()
        self.node_combo.setEditable(True)
        self.node_combo.setMinimumContentsLength(24)
        self.node_combo.setToolTip('any running handeye_calibrator (a node publishing a handeye_ata/Status on '
                                   'NODE/status)')
        self.node_combo.activated.connect(lambda _: self.select_node(self.node_combo.currentText()))
        top.addWidget(self.node_combo, 1)
        refresh = QPushButton('Refresh')
        refresh.clicked.connect(lambda: self.refresh_nodes())
        top.addWidget(refresh)
        self.connection_label = QLabel('')
        top.addWidget(self.connection_label, 2)

        self.splitter = splitter = QSplitter(Qt.Horizontal)
        splitter.addWidget(self._build_session())
        splitter.addWidget(self._build_samples())
        splitter.addWidget(self._build_compute())
        splitter.setStretchFactor(0, 2)
        splitter.setStretchFactor(1, 3)
        splitter.setStretchFactor(2, 3)
        self._sized = False

        self.guidance_label = QLabel('')
        self.guidance_label.setWordWrap(True)
        self.guidance_label.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.message_label = QLabel('')
        self.message_label.setWordWrap(True)
        self.message_label.setTextInteractionFlags(Qt.TextSelectableByMouse)
        guidance = QGroupBox('Guidance')
        gl = QVBoxLayout(guidance)
        gl.addWidget(self.guidance_label)

        layout = QVBoxLayout(self)
        layout.addLayout(top)
        layout.addWidget(splitter, 1)
        layout.addWidget(guidance)
        layout.addWidget(self.message_label)

    def _build_session(self):
        box = QGroupBox('Session')
        form = QFormLayout()
        self.status_labels = {}
        for key, label in (('mode', 'mode'), ('samples', 'samples'), ('file', 'samples file'), ('robot', 'robot'),
                           ('inputs', 'received'), ('pause', 'last sample'), ('skew', 'pairing skew'),
                           ('diversity', 'motion diversity'),
                           ('stereo', 'stereo extrinsic'), ('rejected', 'rejected'),
                           ('last_rejection', 'last rejection'), ('waiting', 'waiting for'), ('warnings', 'warnings')):
            value = QLabel('')
            value.setWordWrap(True)
            value.setTextInteractionFlags(Qt.TextSelectableByMouse)
            self.status_labels[key] = value
            form.addRow(label + ':', value)
        self.axes_plot = AxesPlot()
        layout = QVBoxLayout(box)
        layout.addLayout(form)
        layout.addWidget(QLabel('rotation axes of the robot motions:'))
        layout.addWidget(self.axes_plot, 1)
        return box

    def _build_samples(self):
        box = QGroupBox('Samples')
        self.table = QTableWidget(0, len(COLUMNS))
        self.table.setHorizontalHeaderLabels([name for name, _ in COLUMNS])
        for c, (_, tip) in enumerate(COLUMNS):
            self.table.horizontalHeaderItem(c).setToolTip(tip)
        self.table.setSelectionBehavior(QAbstractItemView.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.SingleSelection)
        self.table.setEditTriggers(QAbstractItemView.NoEditTriggers)
        self.table.verticalHeader().setVisible(False)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeToContents)
        self.table.horizontalHeader().setStretchLastSection(True)
        self.buttons = {}
        row = QHBoxLayout()
        for key, text, slot, tip in (
                ('take', 'Take', self.take, 'take the next valid pair (~take_sample)'),
                ('remove', 'Remove', self._remove_selected, 'remove the selected sample (~remove_sample)'),
                ('reset', 'Reset', self._confirm_reset, 'clear the samples; the node keeps a backup (~reset)')):
            b = QPushButton(text)
            b.setToolTip(tip)
            b.clicked.connect(lambda _=False, s=slot: s())
            self.buttons[key] = b
            row.addWidget(b)
        files = QHBoxLayout()
        self.samples_path = QLineEdit()
        self.samples_path.setPlaceholderText("samples file (empty = the node's samples_file)")
        files.addWidget(self.samples_path, 1)
        for key, text, slot in (('browse_samples', '...', self._browse_samples),
                                ('save_samples', 'Save', lambda: self.save_samples(self.samples_path.text())),
                                ('load_samples', 'Load', lambda: self.load_samples(self.samples_path.text()))):
            b = QPushButton(text)
            b.clicked.connect(lambda _=False, s=slot: s())
            self.buttons[key] = b
            files.addWidget(b)
        layout = QVBoxLayout(box)
        layout.addWidget(self.table, 1)
        layout.addLayout(row)
        layout.addLayout(files)
        return box

    def _build_compute(self):
        box = QGroupBox('Compute')
        grid = QGridLayout()
        self.method_combo = QComboBox()
        self.refine_combo = QComboBox()
        self.stereo_combo = QComboBox()
        for k, (label, combo) in enumerate((('method', self.method_combo), ('refinement', self.refine_combo),
                                            ('stereo', self.stereo_combo))):
            combo.setMinimumContentsLength(len('node default (daniilidis)'))
            combo.setSizeAdjustPolicy(QComboBox.AdjustToMinimumContentsLengthWithIcon)
            grid.addWidget(QLabel(label + ':'), k, 0)
            grid.addWidget(combo, k, 1)
        self._fill_choices(None)
        compute = QPushButton('Compute')
        compute.setToolTip("calibrate from the node's samples (its compute service)")
        compute.clicked.connect(lambda: self.compute())
        self.buttons['compute'] = compute
        compute.setMinimumHeight(48)
        grid.addWidget(compute, 0, 2, 3, 1)
        self.force_check = QCheckBox('publish even when the samples show a setup mistake')
        self.force_check.setToolTip('the node refuses a result its samples contradict (a wrong target size, inverted '
                                    'poses, the setup swapped, ...): this publishes and writes it anyway')
        grid.addWidget(self.force_check, 3, 0, 1, 3)
        grid.setColumnStretch(1, 1)
        self.result_text = QPlainTextEdit()
        self.result_text.setReadOnly(True)
        self.result_text.setLineWrapMode(QPlainTextEdit.WidgetWidth)
        self.bars = ResidualBars()
        save = QHBoxLayout()
        self.result_path = QLineEdit()
        self.result_path.setPlaceholderText("result file (empty = the node's result_file)")
        save.addWidget(self.result_path, 1)
        for key, text, slot in (('browse_result', '...', self._browse_result),
                                ('save_calibration', 'Save calibration',
                                 lambda: self.save_calibration(self.result_path.text()))):
            b = QPushButton(text)
            b.clicked.connect(lambda _=False, s=slot: s())
            self.buttons[key] = b
            save.addWidget(b)
        layout = QVBoxLayout(box)
        layout.addLayout(grid)
        layout.addWidget(self.result_text, 1)
        layout.addWidget(QLabel('residual per sample:'))
        layout.addWidget(self.bars, 1)
        layout.addLayout(save)
        return box

    def _fill_choices(self, status):
        """The method, refinement and stereo choices; the first entry is the node's default (an empty request
        field), named when the node's status says what it is."""
        for combo, key, names in ((self.method_combo, 'method', DEFAULT_METHODS),
                                  (self.refine_combo, 'refine', DEFAULT_REFINEMENTS),
                                  (self.stereo_combo, 'stereo', STEREO_MODES)):
            default = getattr(status, key) if status is not None else ''
            offered = list(status.methods) if key == 'method' and status is not None and status.methods else []
            choices = ['node default' + (' (%s)' % default if default else '')] + (offered or list(names))
            current = combo.currentIndex()
            if [combo.itemText(i) for i in range(combo.count())] == choices:
                continue
            combo.clear()
            combo.addItems(choices)
            combo.setCurrentIndex(max(0, min(current, len(choices) - 1)))

    def showEvent(self, event):
        # The panels' first widths, once the window has its size: session 22 %, samples 42 %, compute the rest.
        super(SessionWidget, self).showEvent(event)
        if not self._sized:
            self._sized = True
            w = self.splitter.width()
            self.splitter.setSizes([int(w * 0.22), int(w * 0.42), w - int(w * 0.22) - int(w * 0.42)])

    # ---- nodes ----------------------------------------------------------------------------------------

    def refresh_nodes(self, select=''):
        """Looks up the running calibrators (on a worker: it asks the master) and selects `select`, else the
        current one, else the first found."""
        def find():
            import rospy
            try:
                nodes = session.find_calibrators(rospy.get_published_topics())
            except Exception as e:  # the master is gone
                self.call_done.emit('find', (False, 'cannot ask the ROS master for the nodes: %s' % e, None))
                nodes = []
            self.nodes_found.emit((nodes, select))
        threading.Thread(target=find, daemon=True).start()

    def _on_nodes_found(self, found):
        nodes, select = found
        current = select or (self.calibrator.node if self.calibrator else '') or (nodes[0] if nodes else '')
        self.node_combo.clear()
        self.node_combo.addItems(nodes)
        if current:
            if current not in nodes:
                self.node_combo.addItem(current)
            self.node_combo.setCurrentText(current)
            if not self.calibrator or self.calibrator.node != current.rstrip('/'):
                self.select_node(current)
        else:
            self.connection_label.setText('no handeye_calibrator running (Refresh when one is)')

    def select_node(self, node):
        """Follows another calibrator node: its status topic, its samples; the views start empty."""
        import rospy
        from geometry_msgs.msg import PoseStamped
        from handeye_ata.msg import Status
        node = node.strip()
        if not node:
            return
        if not node.startswith('/'):
            node = '/' + node
        self._unsubscribe()
        self.calibrator = session.Calibrator(node, self.timeout)
        self.status, self.samples, self.result, self.next_pose = None, [], None, None
        self._status_time = None
        self._subscriber = rospy.Subscriber(self.calibrator.node + '/status', Status, self.status_received.emit,
                                            queue_size=1)
        # The next-best pose, when the node suggests one (latched: the last one comes at once).
        self._next_pose_subscriber = rospy.Subscriber(self.calibrator.node + '/next_pose', PoseStamped,
                                                      self.next_pose_received.emit, queue_size=1)
        self.connection_label.setText('waiting for %s/status' % self.calibrator.node)
        self.result_text.setPlainText('')
        self._show_samples()
        self.list_samples()

    def shutdown(self):
        """Stops following the node (the plugin's shutdown, the window closed)."""
        self._watchdog.stop()
        self._unsubscribe()

    def _unsubscribe(self):
        for subscriber in (self._subscriber, self._next_pose_subscriber):
            if subscriber is not None:
                subscriber.unregister()
        self._subscriber = self._next_pose_subscriber = None

    # ---- actions (each a service call on a worker thread) --------------------------------------------------

    def _run(self, action, fn, *args):
        if self.calibrator is None:
            self._show_message('no calibrator node selected')
            return False
        if action in self._pending:
            return False
        self._pending.add(action)
        self._update_buttons()
        threading.Thread(target=lambda: self.call_done.emit(action, fn(*args)), daemon=True).start()
        return True

    def take(self):
        return self._run('take', lambda: self.calibrator.take())

    def remove(self, index):
        return self._run('remove', lambda: self.calibrator.remove(index))

    def reset(self):
        return self._run('reset', lambda: self.calibrator.reset())

    def save_samples(self, path=''):
        return self._run('save_samples', lambda: self.calibrator.save_samples(path.strip()))

    def load_samples(self, path):
        return self._run('load_samples', lambda: self.calibrator.load_samples(path.strip()))

    def save_calibration(self, path=''):
        return self._run('save_calibration', lambda: self.calibrator.save_calibration(path.strip()))

    def list_samples(self):
        if 'list' in self._pending:
            self._relist = True
            return False
        return self._run('list', lambda: self.calibrator.list_samples())

    def compute(self, method=None, refine=None, stereo=None, force=None):
        """Calls the node's compute service; None takes the combo boxes' (and the force box's) choice (the first
        entry: the node's default, an empty field)."""
        def choice(combo, given):
            if given is not None:
                return given
            return '' if combo.currentIndex() == 0 else combo.currentText().strip()
        request = (choice(self.method_combo, method), choice(self.refine_combo, refine),
                   choice(self.stereo_combo, stereo), self.force_check.isChecked() if force is None else bool(force))
        service = self.status.compute_service if self.status is not None else ''

        def run():
            # The samples as computed, listed after the compute: the request closes a pause still open, whose sample
            # the residuals include. The residuals follow their samples by stamp afterwards.
            answer = self.calibrator.compute(service, *request)
            listed = self.calibrator.list_samples()
            return answer + (listed[2],)
        return self._run('compute', run)

    def busy(self):
        return bool(self._pending)

    def _remove_selected(self):
        rows = self.table.selectionModel().selectedRows()
        if not rows:
            self._show_message('select a sample to remove')
            return
        self.remove(int(self.table.item(rows[0].row(), 0).text()))

    def _confirm_reset(self):
        answer = QMessageBox.question(self, 'Reset the session',
                                      'Clear all %d samples? The node keeps them in a backup file.' % len(self.samples))
        if answer == QMessageBox.Yes:
            self.reset()

    def _browse_samples(self):
        path, _ = QFileDialog.getSaveFileName(self, 'Samples file', self.samples_path.text(), 'YAML (*.yaml *.yml)',
                                              options=QFileDialog.DontConfirmOverwrite)
        if path:
            self.samples_path.setText(path)

    def _browse_result(self):
        path, _ = QFileDialog.getSaveFileName(self, 'Result file', self.result_path.text(), 'YAML (*.yaml *.yml)')
        if path:
            self.result_path.setText(path)

    def _on_call_done(self, action, answer):
        self._pending.discard(action)
        self._update_buttons()
        ok, message, res = answer[:3]
        if action == 'list':
            if res is not None:
                self.samples = list(res.samples)
                self._show_samples()
            elif message:
                self._show_message(message)
            if self._relist:
                self._relist = False
                self.list_samples()
            return
        if action == 'compute':
            listed = answer[3]
            if res is not None:
                if listed is not None:
                    self.samples = list(listed.samples)
                self.result = session.Result(res, self.samples)
                self.result_text.setPlainText('\n'.join(session.format_result(res)))
                self._show_samples()
            self._show_message(('' if ok else 'compute failed: ') + message)
            return
        self._show_message(message if ok else '%s failed: %s' % (action.replace('_', ' '), message))
        if action in ('take', 'remove', 'reset', 'load_samples'):
            self.list_samples()

    def _update_buttons(self):
        for key, button in self.buttons.items():
            action = {'browse_samples': None, 'browse_result': None}.get(key, key)
            button.setEnabled(action not in self._pending)

    # ---- views --------------------------------------------------------------------------------------------

    def _show_message(self, text):
        self.last_message = text
        self.message_label.setText(text)

    def _on_status(self, s):
        changed = self.status is None or (s.samples, s.samples_in_memory) != \
            (self.status.samples, self.status.samples_in_memory)
        self.status = s
        self._status_time = time.time()
        self.connection_label.setText('%s: live' % self.calibrator.node if self.calibrator else '')
        L = self.status_labels
        L['mode'].setText(s.mode + (' (a take is waiting for a valid pair)' if s.sample_requested else ''))
        L['samples'].setText(session.sample_count(s))
        L['file'].setText(s.samples_file)
        L['robot'].setText(session.robot_state(s))
        L['inputs'].setText('%d robot poses, %d observations, %d valid pairs, %d pending; pauses: %d too close, '
                            '%d refused' % (s.robot_poses, s.observations, s.valid_pairs, s.pending, s.skipped_close,
                                            s.pauses_refused))
        if s.last_pause_observations > 0:
            jitter = ''
            if s.last_jitter_rotation_deg >= 0:
                jitter = '; camera jitter %.4f deg, %.4f mm RMS' % (s.last_jitter_rotation_deg,
                                                                    s.last_jitter_translation_mm)
            L['pause'].setText('%d observations averaged%s' % (s.last_pause_observations, jitter))
        else:
            L['pause'].setText('-')
        L['skew'].setText('-' if s.last_skew_s < 0 else '%.2f ms from the nearest robot pose (poses %.2f ms apart)'
                          % (s.last_skew_s * 1e3, s.last_gap_s * 1e3))
        L['diversity'].setText('axis spread %.1f deg, largest rotation %.1f deg, largest translation %.1f mm'
                               % (s.axis_spread_deg, s.max_rotation_deg, s.max_translation_mm))
        L['stereo'].setText(s.stereo_extrinsic_source or '-')
        rejected = session.rejections(s)
        text = ', '.join('%s %d' % r for r in rejected) or 'none'
        if s.robot_poses_rejected:
            text += '; robot poses %d' % s.robot_poses_rejected + (' (%d from the future)' % s.robot_poses_future
                                                                   if s.robot_poses_future else '')
        L['rejected'].setText(text)
        L['last_rejection'].setText(s.last_rejection or '-')
        L['waiting'].setText('\n'.join(s.waiting_for) or '-')
        L['warnings'].setText('\n'.join(s.warnings) or '-')
        self._fill_choices(s)
        self._show_guidance()
        if changed:
            self.list_samples()

    def _check_alive(self):
        """Says so when the node has gone silent (stopped, crashed, or its master is gone); what is shown stays."""
        if self.calibrator is None or self._status_time is None:
            return
        silent = time.time() - self._status_time
        if silent > SILENT_AFTER_S:
            self.connection_label.setText('%s: no status for %.0f s (is it running?)' % (self.calibrator.node, silent))

    def _on_next_pose(self, msg):
        self.next_pose = msg
        self._show_guidance()

    def _show_guidance(self):
        lines = session.guidance(self.status, self.result, self.next_pose)
        self.guidance_label.setText('\n'.join(lines) if lines else 'nothing to add: compute when ready')

    def _show_samples(self):
        rows = session.sample_rows(self.samples)
        self.table.setRowCount(len(rows))
        for r, (index, stamp, rot, trans, has_right) in enumerate(rows):
            residual = self.result.residual(stamp) if self.result else None
            left_out = self.result.rejected(stamp) if self.result else None
            if self.result is None:
                consensus = ''
            elif residual is not None:
                consensus = 'used'
            elif left_out is not None:
                consensus = 'left out (%.3f deg, %.3f mm from the consensus)' % left_out
            else:
                consensus = 'not in the last compute'
            cells = (str(index), '%.3f' % stamp, _fmt(rot, 2), _fmt(trans, 2),
                     _fmt(residual and residual[0], 4), _fmt(residual and residual[1], 4),
                     session.reading_cell(self.samples[r], self.result), consensus)
            for c, text in enumerate(cells):
                item = QTableWidgetItem(text)
                if c < 6:
                    item.setTextAlignment(Qt.AlignRight | Qt.AlignVCenter)
                if left_out is not None:
                    item.setForeground(Qt.red)
                if c == 1:
                    item.setToolTip('stereo: both cameras' if has_right else 'one camera')
                self.table.setItem(r, c, item)
        setup = self.status.setup if self.status is not None else ''
        self.axes_plot.set_axes(session.motion_axes(self.samples, setup or 'eye_in_hand'))
        bars = []
        if self.result is not None:
            index_of = {s.stamp: s.index for s in self.samples}
            for stamp, (rot, trans) in sorted(self.result.residual_by_stamp.items()):
                bars.append((index_of.get(stamp, '-'), rot, trans, False))
            for stamp, (rot, trans) in sorted(self.result.rejected_by_stamp.items()):
                bars.append((index_of.get(stamp, '-'), rot, trans, True))
            bars.sort(key=lambda b: (b[0] == '-', b[0] if b[0] != '-' else 0))
        self.bars.set_bars(bars)
        self._show_guidance()
