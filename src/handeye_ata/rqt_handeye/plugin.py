"""The rqt plugin (plugin.xml): rqt_handeye's widget in an rqt window, on the node rqt_gui_py starts.

The class derives from rqt_gui_py's Plugin where rqt is installed. Without rqt (Debian packages no rqt_gui), the
module still imports and the class derives from QObject with the same interface, so that the widget it wraps runs
standalone (standalone.py) and its plugin glue can be exercised.
"""
import argparse

from python_qt_binding.QtCore import QObject

from handeye_ata.rqt_handeye.widget import SessionWidget

try:
    from rqt_gui_py.plugin import Plugin as PluginBase
    HAVE_RQT = True
except ImportError:
    PluginBase = QObject
    HAVE_RQT = False


def plugin_arguments(argv):
    """The plugin's own arguments (`rqt --standalone handeye_ata.rqt_handeye --args --node /my_calibrator`)."""
    parser = argparse.ArgumentParser(prog='rqt_handeye', add_help=False)
    parser.add_argument('--node', default='', help='the calibrator node (default: the first one running)')
    args, _ = parser.parse_known_args(argv)
    return args


class HandEyePlugin(PluginBase):
    def __init__(self, context):
        super(HandEyePlugin, self).__init__(context)
        self.setObjectName('HandEyePlugin')
        args = plugin_arguments(context.argv())
        self._widget = SessionWidget(node=args.node)
        if context.serial_number() > 1:
            self._widget.setWindowTitle('%s (%d)' % (self._widget.windowTitle(), context.serial_number()))
        context.add_widget(self._widget)

    def widget(self):
        return self._widget

    def shutdown_plugin(self):
        self._widget.shutdown()

    def save_settings(self, plugin_settings, instance_settings):
        # Only which node was followed: everything else is the node's.
        if self._widget.calibrator is not None:
            instance_settings.set_value('node', self._widget.calibrator.node)

    def restore_settings(self, plugin_settings, instance_settings):
        node = instance_settings.value('node')
        if node and self._widget.calibrator is None:
            self._widget.select_node(node)
