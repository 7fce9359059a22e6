"""Driving rqt_handeye's widget from a program (the rostest, the README's screenshot): run the Qt event loop until
something is shown, and save what the screen shows."""
import os
import subprocess
import time


def process_until(app, predicate, timeout, what, interval=0.02):
    """Runs the Qt event loop of `app` until `predicate()` is true; returns its value, or raises AssertionError
    naming `what` after `timeout` s (wall time)."""
    deadline = time.time() + timeout
    while True:
        app.processEvents()
        value = predicate()
        if value:
            return value
        if time.time() > deadline:
            raise AssertionError('timed out after %.1f s waiting for %s' % (timeout, what))
        time.sleep(interval)


def screenshot(path, env=None):
    """Saves the whole X screen of DISPLAY (ImageMagick's `import -window root`, Debian package imagemagick) to the
    PNG `path`, written atomically; raises RuntimeError when import fails."""
    tmp = path + '.tmp.png'
    shot = subprocess.run(['import', '-window', 'root', tmp], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          timeout=60)
    if shot.returncode != 0:
        raise RuntimeError('import failed: %s' % shot.stdout.decode().strip())
    os.replace(tmp, path)
