#!/usr/bin/python3
"""plot_guided.py DIR: the guided-collection benchmark's plot (DIR/guided.png) from DIR/guided_trials.csv or
DIR/guided_trials.csv.gz (handeye_bench_guided): the predicted 1-sigma (median over seeds) and the observed one
(RMS error against the truth over seeds), largest axis, against the number of poses, for the guided, random and
easy_handeye poses."""
import argparse
import csv
import gzip
import math
import os
import sys

import numpy as np


def curves(rows, strategy):
    by_poses = {}
    for r in rows:
        if r['strategy'] == strategy:
            by_poses.setdefault(int(r['poses']), []).append(r)
    out = []
    for k in sorted(by_poses):
        rs = by_poses[k]
        pr = np.median([max(float(r['predicted_rot_deg_' + a]) for a in 'xyz') for r in rs])
        pt = np.median([max(float(r['predicted_trans_mm_' + a]) for a in 'xyz') for r in rs])
        ok = all(r['calibrated'] == '1' for r in rs)
        er = max(math.sqrt(np.mean([float(r['error_rot_deg_' + a]) ** 2 for r in rs])) for a in 'xyz') if ok else np.nan
        et = max(math.sqrt(np.mean([float(r['error_trans_mm_' + a]) ** 2 for r in rs])) for a in 'xyz') if ok \
            else np.nan
        out.append((k, pr, pt, er, et))
    return np.array(out, float)


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument('dir', help='directory holding guided_trials.csv')
    args = p.parse_args()
    path = os.path.join(args.dir, 'guided_trials.csv')
    if not os.path.exists(path) and os.path.exists(path + '.gz'):
        path += '.gz'
    if not os.path.exists(path):
        print('plot_guided.py: %s: no such file (run handeye_bench_guided first)' % path, file=sys.stderr)
        return 1
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    with (gzip.open(path, 'rt') if path.endswith('.gz') else open(path)) as f:
        rows = list(csv.DictReader(f))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for strategy, colour in (('guided', 'C0'), ('random', 'C1'), ('easy_handeye', 'C2')):
        c = curves(rows, strategy)
        c[~np.isfinite(c)] = np.nan
        for ax, col, unit in ((axes[0], 1, 'deg'), (axes[1], 2, 'mm')):
            ax.plot(c[:, 0], c[:, col], '-', color=colour, label=strategy + ' predicted')
            ax.plot(c[:, 0], c[:, col + 2], '--', color=colour, label=strategy + ' observed')
    for ax, what in ((axes[0], 'rotation 1-sigma, largest axis (deg)'),
                     (axes[1], 'translation 1-sigma, largest axis (mm)')):
        ax.set_yscale('log')
        ax.set_xlabel('poses')
        ax.set_ylabel(what)
        ax.grid(True, which='both', alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle('Simulated ECM: guided (next-best pose) vs random vs easy_handeye pattern (predicted: median; '
                 'observed: RMS error over seeds)', fontsize=9)
    fig.tight_layout()
    out = os.path.join(args.dir, 'guided.png')
    fig.savefig(out, dpi=110)
    print('wrote ' + out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
