"""The two small plots of rqt_handeye, drawn with QPainter: the robot motions' rotation axes on a polar plot, and
the per-sample residuals of the last calibration as bars."""
import math

from python_qt_binding.QtCore import QPointF, QRectF, QSize, Qt
from python_qt_binding.QtGui import QColor, QPainter, QPen
from python_qt_binding.QtWidgets import QSizePolicy, QWidget

from handeye_ata.rqt_handeye.session import polar_position

AXIS_COLOUR = QColor(30, 110, 200)
ROTATION_COLOUR = QColor(30, 110, 200)
TRANSLATION_COLOUR = QColor(230, 140, 20)
LEFT_OUT_COLOUR = QColor(200, 40, 40)
GRID_COLOUR = QColor(170, 170, 170)


class AxesPlot(QWidget):
    """Rotation axes of the robot motions in the parent frame, seen from above its z axis: the centre is z, the
    rim the x-y plane (angle from z, 30 deg rings); a dot per motion, larger for larger rotations. Axes that cover
    the disk allow a calibration; dots in one spot (all rotations about one axis) do not."""

    def __init__(self, parent=None):
        super(AxesPlot, self).__init__(parent)
        self.points = []  # [(azimuth rad, angle from z deg, motion angle deg)]
        self.setMinimumSize(160, 160)
        self.setSizePolicy(QSizePolicy.Preferred, QSizePolicy.Preferred)
        self.setToolTip('rotation axes of the robot motions between every two samples (parent frame; centre = z '
                        'axis, rim = x-y plane); dot size = rotation angle')

    def sizeHint(self):
        return QSize(220, 220)

    def set_axes(self, axes):
        """axes: [(unit axis, angle deg)] (session.motion_axes)."""
        self.points = [polar_position(a) + (angle,) for a, angle in axes]
        self.update()

    def paintEvent(self, event):
        p = QPainter(self)
        p.setRenderHint(QPainter.Antialiasing)
        size = min(self.width(), self.height()) - 24
        c = QPointF(self.width() / 2.0, self.height() / 2.0)
        radius = size / 2.0
        p.setPen(QPen(GRID_COLOUR, 1))
        for ring in (30, 60, 90):
            r = radius * ring / 90.0
            p.drawEllipse(c, r, r)
        p.drawLine(QPointF(c.x() - radius, c.y()), QPointF(c.x() + radius, c.y()))
        p.drawLine(QPointF(c.x(), c.y() - radius), QPointF(c.x(), c.y() + radius))
        p.setPen(QPen(Qt.black))
        p.drawText(QPointF(c.x() + radius + 2, c.y() - 2), 'x')
        p.drawText(QPointF(c.x() + 2, c.y() - radius - 2), 'y')
        p.drawText(QPointF(c.x() + 3, c.y() + 12), 'z')
        largest = max([a for _, _, a in self.points] or [1.0])
        p.setPen(Qt.NoPen)
        colour = QColor(AXIS_COLOUR)
        colour.setAlpha(150)
        p.setBrush(colour)
        for azimuth, from_z, angle in self.points:
            r = radius * from_z / 90.0
            pos = QPointF(c.x() + r * math.cos(azimuth), c.y() - r * math.sin(azimuth))
            dot = 2.0 + 4.0 * angle / largest
            p.drawEllipse(pos, dot, dot)
        if not self.points:
            p.setPen(QPen(Qt.darkGray))
            p.drawText(QRectF(0, 0, self.width(), self.height()), Qt.AlignCenter, 'no motions yet')
        p.end()


class ResidualBars(QWidget):
    """Per-sample residuals of the last calibration: for each sample a rotation bar (deg, left scale) and a
    translation bar (mm, right scale); samples the consensus step left out are marked red, with their distance
    from the consensus."""

    def __init__(self, parent=None):
        super(ResidualBars, self).__init__(parent)
        self.bars = []  # [(label, rotation deg, translation mm, left out)]
        self.setMinimumSize(240, 140)
        self.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Preferred)
        self.setToolTip('residual of every sample after the last compute: rotation (blue, deg) and translation '
                        '(orange, mm); red = left out by the consensus step (its distance from the consensus)')

    def sizeHint(self):
        return QSize(360, 160)

    def set_bars(self, bars):
        self.bars = list(bars)
        self.update()

    def paintEvent(self, event):
        p = QPainter(self)
        p.setRenderHint(QPainter.Antialiasing)
        left, right, top, bottom = 46.0, 46.0, 8.0, 18.0
        w = self.width() - left - right
        h = self.height() - top - bottom
        if not self.bars or w <= 0 or h <= 0:
            p.setPen(QPen(Qt.darkGray))
            p.drawText(QRectF(0, 0, self.width(), self.height()), Qt.AlignCenter, 'no calibration yet')
            p.end()
            return
        max_rot = max(b[1] for b in self.bars) or 1.0
        max_trans = max(b[2] for b in self.bars) or 1.0
        p.setPen(QPen(GRID_COLOUR))
        p.drawLine(QPointF(left, top + h), QPointF(left + w, top + h))
        p.setPen(QPen(ROTATION_COLOUR))
        p.drawText(QRectF(0, top, left - 4, 14), Qt.AlignRight, '%.3g' % max_rot)
        p.drawText(QRectF(0, top + 14, left - 4, 14), Qt.AlignRight, 'deg')
        p.setPen(QPen(TRANSLATION_COLOUR))
        p.drawText(QRectF(left + w + 4, top, right - 4, 14), Qt.AlignLeft, '%.3g' % max_trans)
        p.drawText(QRectF(left + w + 4, top + 14, right - 4, 14), Qt.AlignLeft, 'mm')
        slot = w / len(self.bars)
        bar = max(1.0, slot * 0.38)
        for k, (label, rot, trans, left_out) in enumerate(self.bars):
            x = left + k * slot + slot * 0.1
            p.setPen(Qt.NoPen)
            p.setBrush(LEFT_OUT_COLOUR if left_out else ROTATION_COLOUR)
            rh = h * min(rot / max_rot, 1.0)
            p.drawRect(QRectF(x, top + h - rh, bar, rh))
            p.setBrush(LEFT_OUT_COLOUR.lighter(130) if left_out else TRANSLATION_COLOUR)
            th = h * min(trans / max_trans, 1.0)
            p.drawRect(QRectF(x + bar, top + h - th, bar, th))
            if slot >= 14 or k % max(1, int(14 / slot) + 1) == 0:
                p.setPen(QPen(LEFT_OUT_COLOUR if left_out else Qt.black))
                p.drawText(QRectF(x - 4, top + h + 2, 2 * bar + 8, bottom), Qt.AlignHCenter, str(label))
        p.end()
