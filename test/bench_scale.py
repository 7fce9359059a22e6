#!/usr/bin/python3
"""Time and memory of handeye_calibrate against the number of samples (a measurement, not a test).

For each size: handeye_synth writes a seeded synthetic samples file (the paper's protocol, noise on both poses),
then handeye_calibrate runs on it with the default settings (consensus, ATA, pose refinement with its covariance,
Eq. 30 validation) or with the options given after --; the wall time and the peak resident memory of each run
(getrusage of the child) are printed as a table, with the solver's own time and what the result says it
subsampled. Each run is limited in address space (--mem-limit-gib) so that a run that grows without bound fails
with bad_alloc instead of taking the machine.

  test/bench_scale.py --bin-dir .ws/devel/lib/handeye_ata --sizes 1000,3000,10000,100000
  test/bench_scale.py --bin-dir OTHER_BUILD/devel/lib/handeye_ata -- --pairs consecutive --validate false"""
import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

import yaml


def run_limited(cmd, mem_limit_bytes, timeout):
    """Runs cmd with an address-space limit; returns (exit code or None on timeout, wall s, stdout, stderr)."""
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (mem_limit_bytes, mem_limit_bytes))
    t0 = time.time()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=limit)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        out, err = p.communicate()
        return None, time.time() - t0, out.decode(), 'timed out'
    return p.returncode, time.time() - t0, out.decode(), err.decode()


def measure(cmd, mem_limit_bytes, timeout):
    """run_limited with the run's peak RSS: a forked shim whose only child is the run, so that its
    RUSAGE_CHILDREN maximum is the run's own."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        code, wall, out, err = run_limited(cmd, mem_limit_bytes, timeout)
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
        with os.fdopen(w, 'w') as f:  # the last lines of the output are enough
            json.dump({'code': code, 'wall': wall, 'peak': peak, 'out': out[-20000:], 'err': err[-20000:]}, f)
        os._exit(0)
    os.close(w)
    with os.fdopen(r) as f:
        data = json.load(f)
    os.waitpid(pid, 0)
    return data


def subsampled_lines(result_path):
    """The result file's `subsampled` list, read on its own (the file holds every residual: slow to parse)."""
    block = []
    with open(result_path) as f:
        for line in f:
            if block and not line.startswith('  - '):
                break
            if block or line.startswith('subsampled:'):
                block.append(line)
    return (yaml.safe_load(''.join(block)) or {}).get('subsampled', []) if block else []


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--bin-dir', required=True, help='directory of handeye_synth and handeye_calibrate')
    ap.add_argument('--sizes', default='1000,3000,10000,100000', help='numbers of samples (default %(default)s)')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--mem-limit-gib', type=float, default=8.0, help='address-space limit per run (default 8)')
    ap.add_argument('--timeout', type=float, default=1800.0, help='time limit per run, s (default 1800)')
    ap.add_argument('--work-dir', help='where the samples files go (default: a temporary directory, removed)')
    ap.add_argument('calibrate_args', nargs='*', help='after --: options of handeye_calibrate')
    args = ap.parse_args()
    tool = lambda name: os.path.join(args.bin_dir, name)  # noqa: E731
    for name in ('handeye_synth', 'handeye_calibrate'):
        if not os.access(tool(name), os.X_OK):
            ap.error('%s: not found or not executable' % tool(name))
    work = args.work_dir or tempfile.mkdtemp(prefix='handeye_bench_scale_')
    os.makedirs(work, exist_ok=True)
    limit = int(args.mem_limit_gib * (1 << 30))
    print('handeye_calibrate %s (%s), address space limit %.1f GiB' %
          (' '.join(args.calibrate_args) or '(defaults)', args.bin_dir, args.mem_limit_gib))
    print('| samples | exit | wall s | peak MiB | solve s | what was subsampled |')
    print('|---|---|---|---|---|---|')
    for n in [int(s) for s in args.sizes.split(',')]:
        samples = os.path.join(work, 'samples_%d_seed%d.yaml' % (n, args.seed))
        if not os.path.exists(samples):
            subprocess.run([tool('handeye_synth'), '--out', samples, '--poses', str(n), '--seed', str(args.seed),
                            '--motion-rotation-deg', '30', '--motion-translation-mm', '100', '--robot-noise-deg',
                            '0.05', '--robot-noise-mm', '0.2', '--camera-noise-deg', '0.1', '--camera-noise-mm', '0.5'],
                           check=True, stdout=subprocess.DEVNULL)
        result = os.path.join(work, 'result_%d.yaml' % n)
        if os.path.exists(result):
            os.remove(result)
        m = measure([tool('handeye_calibrate'), '--samples', samples, '--output', result] + args.calibrate_args,
                    limit, args.timeout)
        solve = re.search(r'; ([0-9.]+) ms\n', m['out'])
        notes = []
        if m['code'] == 0 and os.path.exists(result):
            notes = subsampled_lines(result)
        else:
            notes = [(m['err'].strip().split('\n') or [''])[-1][:120]]
        print('| %d | %s | %.1f | %.0f | %s | %s |' % (
            n, m['code'], m['wall'], m['peak'], '%.1f' % (float(solve.group(1)) / 1000.0) if solve else '-',
            '; '.join(notes) or '-'))
        sys.stdout.flush()
    if not args.work_dir:
        subprocess.run(['rm', '-rf', work])
    return 0


if __name__ == '__main__':
    sys.exit(main())
