"""rqt_handeye as a program of its own: the plugin's widget in a window, with a ROS node of its own.

  rosrun handeye_ata rqt_handeye [--node /handeye_calibrator]
"""
import argparse
import signal
import sys

DESCRIPTION = """rqt_handeye: the calibration session of a running handeye_calibrator node in a window.

Shows the node's live ~status (samples, rejections by reason, motion diversity with a polar plot of the rotation
axes, pairing skew, stereo extrinsic source, warnings), its samples (motion from the previous sample, residuals
after the last compute, the samples the consensus step left out), takes, removes, resets, saves and loads samples,
computes (method, refinement and stereo choices; the result with its 1-sigma per axis, verdict and Eq. 30
cross-validation; residuals per sample) and saves the calibration, all through the node's services and topics.
The same widget is an rqt plugin where rqt is installed (rqt --standalone handeye_ata.rqt_handeye).
"""


def main(argv=None):
    argv = sys.argv if argv is None else argv
    import rospy
    parser = argparse.ArgumentParser(prog='rqt_handeye', description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--node', default='', help='the calibrator node to follow (default: the first one running)')
    parser.add_argument('--timeout', type=float, default=5.0,
                        help='seconds to wait for a service of the node (default %(default)s)')
    args, qt_args = parser.parse_known_args(rospy.myargv(argv)[1:])

    from python_qt_binding.QtCore import QTimer
    from python_qt_binding.QtWidgets import QApplication
    from handeye_ata.rqt_handeye.widget import SessionWidget

    rospy.init_node('rqt_handeye', anonymous=True, disable_signals=True)
    app = QApplication([argv[0]] + qt_args)
    widget = SessionWidget(node=args.node, timeout=args.timeout)
    widget.resize(1500, 850)
    widget.show()
    # Ctrl-C in the terminal closes the window: Python handles signals only while it runs, so let it run.
    signal.signal(signal.SIGINT, lambda *_: app.quit())
    signal.signal(signal.SIGTERM, lambda *_: app.quit())
    timer = QTimer()
    timer.timeout.connect(lambda: None)
    timer.start(200)
    code = app.exec_()
    widget.shutdown()
    rospy.signal_shutdown('window closed')
    return code


if __name__ == '__main__':
    sys.exit(main())
