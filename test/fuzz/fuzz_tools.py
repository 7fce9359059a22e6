#!/usr/bin/python3
"""Hostile input to the offline tools, as a fuzzer: mutated samples files, solver settings and command lines for
handeye_calibrate, mutated command lines for handeye_synth, and mutated camera, target, detector-settings and
image files for detect_target. Every case is drawn from a fixed seed, so a run is reproducible case by case.

What every case must show:
  - no signal (abort, segmentation fault) and no hang (a time limit per run);
  - exit 0 only with a finite, plausible result: a result file whose transform, residuals and figures are finite
    numbers (translations within 1 km, unit quaternions), a samples file that reads back the same way, one
    detection entry per image; and nothing on stderr (no library chatter);
  - handeye_calibrate's exit 3 (the samples contradict the setup: a wrong target size, inverted poses, ...) with
    such a result file all the same, whose `diagnosis` list names the mistake, and exactly one line on stderr
    saying so;
  - otherwise exit 1 (bad input) or 2 (usage), and exactly one line on stderr that names the file (or the flag)
    and what is wrong with it.

Run by ctest (a few hundred cases of each kind); `make fuzz` runs thousands (FUZZ_CASES, FUZZ_SEED)."""
import argparse
import concurrent.futures
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

import yaml

HOSTILE_NUMBERS = ['nan', '.nan', 'inf', '-inf', '.inf', '1e308', '-1.8e308', '1e-320', '0', '-0', '-1', '-5',
                   '2147483648', '-2147483649', '9223372036854775808', '1e19', '0.5', '3', '1e6', '1e-12']
HOSTILE_VALUES = HOSTILE_NUMBERS + ['abc', '""', "''", '[]', '{}', '[1, 2]', '{a: 1}', 'null', '~', 'true', 'no',
                                    '&a 1', '*a', '!!binary AAAA', '"\\u0000"', 'x' * 300]
# Command-line values: numbers, words and shell-free oddities.
CLI_VALUES = HOSTILE_NUMBERS + ['abc', '', ' ', '1,2', '0x10', '1e', '--', 'all', 'none', 'pose', 'motion', 'on',
                                'off', 'auto', 'true', 'false', 'identity', 'ata', 'park', 'huber', 'cauchy',
                                'consecutive', 'eye_on_base', '/dev/zero', '/nonexistent/file.yaml']
STRAY = re.compile(r'libpng|Logging before InitGoogleLogging|CHOLMOD|SuiteSparse|WARNING:|^[IWEF]\d{4} ', re.M)
MAX_TRANSLATION_M = 1000.0


class Failure(Exception):
    pass


# ---- checks of a run --------------------------------------------------------------------------------------------

def finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def check_pose(p, where):
    if not isinstance(p, dict):
        raise Failure('%s: not a pose' % where)
    t, q = p.get('translation'), p.get('rotation')
    if not (isinstance(t, list) and len(t) == 3 and all(finite(v) for v in t)):
        raise Failure('%s.translation not 3 finite numbers: %r' % (where, t))
    if not (isinstance(q, list) and len(q) == 4 and all(finite(v) for v in q)):
        raise Failure('%s.rotation not 4 finite numbers: %r' % (where, q))
    if math.sqrt(sum(v * v for v in t)) > MAX_TRANSLATION_M:
        raise Failure('%s.translation beyond %g m: %r' % (where, MAX_TRANSLATION_M, t))
    if abs(math.sqrt(sum(v * v for v in q)) - 1.0) > 1e-3:
        raise Failure('%s.rotation not a unit quaternion: %r' % (where, q))


def check_numbers(node, where):
    """Every number anywhere in a parsed document is finite."""
    if isinstance(node, dict):
        for k, v in node.items():
            check_numbers(v, '%s.%s' % (where, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            check_numbers(v, '%s[%d]' % (where, i))
    elif isinstance(node, float) and not math.isfinite(node):
        raise Failure('%s is %r' % (where, node))
    elif isinstance(node, str) and node.strip().lower() in ('nan', '.nan', 'inf', '-inf', '.inf', '-.inf'):
        raise Failure('%s is %r' % (where, node))


def load_yaml_file(path):
    with open(path) as f:
        return yaml.safe_load(f)


def check_result_file(path, code=0):
    """The result file of a run that exited `code`: 0 without a diagnosis, 3 with one."""
    if not os.path.isfile(path):
        raise Failure('exit %d but no result file %s' % (code, path))
    r = load_yaml_file(path)
    diagnosis = r.get('diagnosis')
    if code == 3 and not (isinstance(diagnosis, list) and diagnosis and all(d.get('cause') for d in diagnosis)):
        raise Failure('exit 3 but no diagnosis in the result file: %r' % diagnosis)
    if code == 0 and diagnosis:
        raise Failure('exit 0 with a diagnosis in the result file: %r' % diagnosis)
    check_numbers(r, 'result')
    check_pose(r.get('transform'), 'result.transform')
    if 'transform_right' in r:
        check_pose(r['transform_right'], 'result.transform_right')
    rms = r.get('residual_rms', {})
    for k in ('rotation_deg', 'translation_mm'):
        if not (finite(rms.get(k)) and rms.get(k) >= 0):
            raise Failure('result.residual_rms.%s = %r' % (k, rms.get(k)))
    if not (isinstance(r.get('samples_used'), int) and r['samples_used'] >= 3):
        raise Failure('result.samples_used = %r' % r.get('samples_used'))
    if not str(r.get('diagnostics', {}).get('verdict', '')):
        raise Failure('result without a verdict')


def check_samples_file(path):
    if not os.path.isfile(path):
        raise Failure('exit 0 but no samples file %s' % path)
    s = load_yaml_file(path)
    check_numbers(s, 'samples file')
    for i, sample in enumerate(s.get('samples', [])):
        check_pose(sample.get('robot'), 'samples[%d].robot' % i)
        check_pose(sample.get('camera'), 'samples[%d].camera' % i)
        if 'camera_right' in sample:
            check_pose(sample['camera_right'], 'samples[%d].camera_right' % i)
    if len(s.get('samples', [])) < 1:
        raise Failure('samples file without samples')


def check_detections(out, images):
    entries = yaml.safe_load(out) if out.strip() else []
    if not isinstance(entries, list) or len(entries) != len(images):
        raise Failure('%d detection entries for %d images' % (len(entries) if isinstance(entries, list) else -1,
                                                              len(images)))
    for k, e in enumerate(entries):
        if e.get('ok'):
            check_pose(e.get('pose'), 'entry %d pose' % k)
            if not finite(e.get('rms_px')):
                raise Failure('entry %d rms_px = %r' % (k, e.get('rms_px')))
        elif not str(e.get('reason', '')).strip() or '\n' in str(e.get('reason')):
            raise Failure('entry %d has no one-line reason: %r' % (k, e.get('reason')))


class Run(object):
    def __init__(self, cmd, timeout):
        self.cmd = cmd
        t0 = time.time()
        try:
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=timeout,
                               stdin=subprocess.DEVNULL)
        except subprocess.TimeoutExpired as e:
            self.code, self.out, self.err = None, (e.stdout or b'').decode(errors='replace'), ''
            self.seconds = time.time() - t0
            return
        self.seconds = time.time() - t0
        self.code = p.returncode
        self.out = p.stdout.decode(errors='replace')
        self.err = p.stderr.decode(errors='replace')


def judge(run, on_success, names):
    """The rules of the file comment; `names`: strings of which the error line must contain one (the file or the
    flag that was mutated)."""
    if run.code is None:
        raise Failure('hang: no exit within the time limit')
    if run.code < 0:
        raise Failure('killed by signal %d; stderr: %s' % (-run.code, run.err[-500:]))
    if run.code == 0:
        if run.err.strip():
            raise Failure('exit 0 with output on stderr: %r' % run.err[:300])
        if STRAY.search(run.out):
            raise Failure('exit 0 with library output on stdout: %r' % STRAY.search(run.out).group(0))
        on_success(run)
        return 'ok'
    if run.code == 3 and os.path.basename(run.cmd[0]) == 'handeye_calibrate':
        lines = [ln for ln in run.err.split('\n') if ln.strip()]
        if len(lines) != 1 or 'the samples contradict the setup' not in lines[0]:
            raise Failure('exit 3 without the one line naming the setup mistake: %r' % run.err[:600])
        on_success(run)
        return 'contradicted'
    if run.code not in (1, 2):
        raise Failure('exit code %d; stderr: %s' % (run.code, run.err[-500:]))
    lines = [ln for ln in run.err.split('\n') if ln.strip()]
    if len(lines) != 1:
        raise Failure('exit %d with %d lines on stderr (one expected): %r' % (run.code, len(lines), run.err[:600]))
    line = lines[0]
    if names and not any(n in line for n in names):
        raise Failure('the error line names none of %r: %r' % (names, line))
    # "NAME: field: reason": something must follow the name.
    if names:
        named = [n for n in names if n in line][0]
        after = re.search(re.escape(named) + r'[^:]*:\s*\S', line)
        before = re.search(r'\S+:\s*\S.*' + re.escape(named), line)
        if not after and not before:
            raise Failure('the error line says nothing after %r: %r' % (named, line))
    return 'error'


# ---- mutations --------------------------------------------------------------------------------------------------

NUMBER = re.compile(r'(?<![\w.])-?\d+(\.\d+)?(e[-+]?\d+)?(?![\w.])')
KEY = re.compile(r'([A-Za-z_][A-Za-z_0-9]*):')


def mutate_text(text, rng):
    """One to three edits of a YAML text: values, keys, lines, structure."""
    for _ in range(rng.choice([1, 1, 1, 2, 3])):
        text = rng.choice(TEXT_MUTATIONS)(text, rng)
    return text


def m_number(text, rng):
    spans = [m.span() for m in NUMBER.finditer(text)]
    if not spans:
        return text
    a, b = rng.choice(spans)
    return text[:a] + rng.choice(HOSTILE_VALUES) + text[b:]


def m_huge_number(text, rng):
    spans = [m.span() for m in NUMBER.finditer(text)]
    if not spans:
        return text
    a, b = rng.choice(spans)
    return text[:a] + rng.choice(['1e308', '1.8e308', '-1e300', '1e30', '123456789', '1e-300']) + text[b:]


def m_duplicate_line(text, rng):
    lines = text.split('\n')
    k = rng.randrange(len(lines))
    lines.insert(k + rng.choice([0, 1]), lines[k])
    return '\n'.join(lines)


def m_duplicate_key(text, rng):
    """A key of the same mapping given again with another value (yaml-cpp keeps the first)."""
    lines = text.split('\n')
    cands = [i for i, l in enumerate(lines) if re.match(r'^\s*[A-Za-z_]\w*:\s*\S', l)]
    if not cands:
        return text
    i = rng.choice(cands)
    indent = re.match(r'^(\s*)', lines[i]).group(1)
    key = lines[i].strip().split(':')[0]
    lines.insert(i + 1, '%s%s: %s' % (indent, key, rng.choice(HOSTILE_VALUES[:20])))
    return '\n'.join(lines)


def m_delete_line(text, rng):
    lines = text.split('\n')
    del lines[rng.randrange(len(lines))]
    return '\n'.join(lines)


def m_swap_lines(text, rng):
    lines = text.split('\n')
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    lines[i], lines[j] = lines[j], lines[i]
    return '\n'.join(lines)


def m_truncate(text, rng):
    return text[:rng.randrange(len(text) + 1)]


def m_garbage_char(text, rng):
    k = rng.randrange(len(text) + 1)
    return text[:k] + rng.choice(['{', '}', '[', ']', ':', '-', '&', '*', '!', '|', '>', '%', '@', '`', '"', "'",
                                  '\t', '\x00', '\xff', ',', '?', '#']) + text[k:]


def m_rename_key(text, rng):
    keys = [m.span(1) for m in KEY.finditer(text)]
    if not keys:
        return text
    a, b = rng.choice(keys)
    return text[:a] + rng.choice(['samples', 'format', 'setup', 'robot', 'camera', 'x', 'stamp', 'frames', 'K',
                                  'method', 'sigmas', 'type', 'cols', 'rows', 'unknown_key']) + text[b:]


def m_nonscalar_key(text, rng):
    lines = text.split('\n')
    k = rng.randrange(len(lines) + 1)
    lines.insert(k, rng.choice(['? [a]\n: 1', '? {a: 1}\n: 2', '[x]: 1', '{k: v}: 3', '? \n: 4', '~: 5',
                                '&k key: 1', '*k : 2']))
    return '\n'.join(lines)


def m_replace_value(text, rng):
    """A whole mapping or list value replaced by a scalar, or a scalar by a structure."""
    lines = text.split('\n')
    cands = [i for i, l in enumerate(lines) if ': ' in l]
    if not cands:
        return text
    i = rng.choice(cands)
    head = lines[i].split(': ')[0]
    nested = ['[[[[[[1]]]]]]', '{a: {b: {c: 1}}}', '[1, 2, 3, 4]', '{translation: [0, 0, 0]}']
    lines[i] = head + ': ' + rng.choice(HOSTILE_VALUES + nested)
    return '\n'.join(lines)


def m_alias_bomb(text, rng):
    bomb = 'bomb0: &b0 [x, x, x, x, x, x, x, x, x]\n'
    for level in range(1, 9):
        bomb += 'bomb%d: &b%d [%s]\n' % (level, level, ', '.join(['*b%d' % (level - 1)] * 9))
    return bomb + text if rng.random() < 0.5 else text + '\n' + bomb


def m_deep_nesting(text, rng):
    depth = rng.choice([50, 500, 5000, 100000])
    return text + '\n' + 'deep: ' + '[' * depth + ']' * depth + '\n'


def m_second_document(text, rng):
    return text + '\n---\n' + text


TEXT_MUTATIONS = [m_number, m_number, m_number, m_huge_number, m_duplicate_line, m_duplicate_key, m_duplicate_key,
                  m_delete_line, m_swap_lines, m_truncate, m_garbage_char, m_rename_key, m_nonscalar_key,
                  m_replace_value, m_replace_value, m_alias_bomb, m_deep_nesting, m_second_document]


def plausible_value(flag, rng):
    """A value a user could mean for a flag of handeye_calibrate or handeye_synth (the tool still decides)."""
    words = {'method': ['ata', 'idq', 'tsai', 'park', 'daniilidis', 'all'], 'refine': ['none', 'motion', 'pose', 'all'],
             'stereo': ['auto', 'on', 'off'], 'ata-init': ['identity', 'park', 'tsai', 'idq'],
             'pairs': ['all', 'consecutive'], 'robust-loss': ['none', 'huber', 'cauchy'],
             'ata-weighting': ['residual', 'length_scale'], 'validate': ['true', 'false'],
             'reject-outliers': ['true', 'false'], 'setup': ['eye_in_hand', 'eye_on_base']}
    name = flag.lstrip('-')
    if name in words:
        return rng.choice(words[name])
    if any(w in name for w in ('iterations', 'hypotheses', 'min-samples', 'folds', 'leave-one-out', 'max-pairs',
                               'poses', 'corrupt', 'seed')):
        return str(rng.choice([0, 1, 2, 3, 4, 5, 10, 20, 50, 100, 1000]))
    if name.endswith('-deg'):
        return '%g' % rng.uniform(0, 100)
    if name.endswith('-m'):
        return '%g' % 10 ** rng.uniform(-6, 0)
    if name.endswith('-mm'):
        return '%g' % rng.uniform(0, 20)
    return '%g' % 10 ** rng.uniform(-5, 3)


def semantic_samples(text, rng):
    """A well-formed samples file whose content is hostile: degenerate, duplicated, extreme or inconsistent."""
    doc = yaml.safe_load(text)
    samples = doc['samples']
    kind = rng.choice(['few', 'duplicate', 'one_rotation', 'scale', 'scale', 'identity_robot', 'swap', 'identical',
                       'tiny_rotations', 'stamps', 'drop_right', 'stereo_block', 'corners', 'intrinsics',
                       'eye_on_base', 'far_target'])
    if kind == 'few':
        doc['samples'] = samples[:rng.choice([0, 1, 2, 3, 4])]
    elif kind == 'duplicate':
        k = rng.randrange(len(samples))
        doc['samples'] = samples + [samples[k]] * rng.choice([1, 5, 20])
    elif kind == 'one_rotation':  # every robot pose turned the same way: parallel or no axes
        for smp in samples:
            smp['robot']['rotation'] = list(samples[0]['robot']['rotation'])
    elif kind == 'scale':
        f = rng.choice([1e-6, 1e-3, 1e2, 1e3, 3e3, 1e6])
        for smp in samples:
            for key in ('robot', 'camera', 'camera_right'):
                if key in smp:
                    smp[key]['translation'] = [v * f for v in smp[key]['translation']]
    elif kind == 'identity_robot':
        samples[rng.randrange(len(samples))]['robot'] = {'translation': [0.0, 0.0, 0.0], 'rotation': [0, 0, 0, 1.0]}
    elif kind == 'swap':
        i, j = rng.randrange(len(samples)), rng.randrange(len(samples))
        samples[i]['camera'], samples[j]['camera'] = samples[j]['camera'], samples[i]['camera']
    elif kind == 'identical':
        doc['samples'] = [samples[0]] * len(samples)
    elif kind == 'tiny_rotations':
        for smp in samples:
            q = smp['robot']['rotation']
            smp['robot']['rotation'] = [1e-4 * q[0], 1e-4 * q[1], 1e-4 * q[2], 1.0]
    elif kind == 'stamps':
        for smp in samples:
            smp['stamp'] = rng.choice([-1e300, 1e300, 0.0, -5.0, 1e18])
    elif kind == 'drop_right':
        samples[rng.randrange(len(samples))].pop('camera_right', None)
    elif kind == 'stereo_block':
        doc['stereo'] = rng.choice([None, {'translation': [0.0, 0.0, 0.0], 'rotation': [0, 0, 0, 1.0]},
                                    {'translation': [5.0, 0.0, 0.0], 'rotation': [1.0, 0, 0, 0]}])
    elif kind == 'corners' and 'target_points' in doc:
        for smp in samples:
            if 'corners' in smp:
                smp['corners'] = [[u * 1e6, v] for u, v in smp['corners']]
    elif kind == 'intrinsics' and 'camera_info' in doc:
        doc['camera_info']['K'] = [rng.choice([1e-9, 1e9, 0.0, -500.0]), 0, 320, 0, 500, 240, 0, 0, 1]
    elif kind == 'eye_on_base':
        doc['setup'] = 'eye_on_base'
    elif kind == 'far_target':
        for smp in samples:
            smp['camera']['translation'] = [v + 900.0 for v in smp['camera']['translation']]
    return yaml.safe_dump(doc, default_flow_style=None, width=10 ** 6)


def special_file(folder, rng):
    """A path that is not a small regular file: a named pipe, a device, a directory, a missing file, a huge file."""
    kind = rng.choice(['fifo', 'zero', 'dir', 'missing', 'empty', 'big', 'binary'])
    path = os.path.join(folder, 'special_' + kind)
    if kind == 'fifo':
        if not os.path.exists(path):
            os.mkfifo(path)
    elif kind == 'zero':
        return '/dev/zero'
    elif kind == 'dir':
        os.makedirs(path, exist_ok=True)
    elif kind == 'missing':
        return path + '_does_not_exist'
    elif kind == 'empty':
        open(path, 'w').close()
    elif kind == 'big':
        if not os.path.exists(path):
            with open(path, 'wb') as f:  # sparse: the size of a huge file without the disk space
                f.truncate(300 << 20)
    elif kind == 'binary':
        with open(path, 'wb') as f:
            f.write(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 2000))))
    return path


# ---- the kinds of cases -----------------------------------------------------------------------------------------

class Fuzzer(object):
    def __init__(self, args):
        self.args = args
        self.bin = args.bin_dir
        self.work = tempfile.mkdtemp(prefix='handeye_fuzz_')
        self.failures = []
        self.counts = {}
        self.seconds = {}
        self.prepare()

    def tool(self, name):
        return os.path.join(self.bin, name)

    def prepare(self):
        """The unmutated inputs: synthetic samples (mono, stereo with pixels), the shipped solver settings, a
        camera, two targets, detector settings and rendered images."""
        w = self.work
        self.samples = []
        for name, extra in (('mono', []), ('stereo', ['--stereo', '--pixels'])):
            path = os.path.join(w, 'base_%s.yaml' % name)
            subprocess.run([self.tool('handeye_synth'), '--out', path, '--poses', '8', '--robot-noise-deg', '0.05',
                            '--robot-noise-mm', '0.1', '--camera-noise-deg', '0.05', '--camera-noise-mm', '0.1',
                            '--seed', '3'] + extra, check=True, stdout=subprocess.DEVNULL)
            self.samples.append(path)
        self.config = os.path.join(self.args.package_dir, 'config', 'calibration.yaml')
        self.camera = os.path.join(self.args.package_dir, 'test', 'data', 'camera_640x480.yaml')
        self.targets = [os.path.join(self.args.package_dir, 'config', 'targets', t)
                        for t in ('chessboard_9x6_8mm.yaml', 'apriltag_grid_4x3_12mm.yaml')]
        self.detector_config = os.path.join(self.args.package_dir, 'config', 'target_detector.yaml')
        self.images = {}
        for target in self.targets:
            out = os.path.join(w, 'image_%s.png' % os.path.basename(target).split('.')[0])
            subprocess.run([self.tool('render_target'), '--camera', self.camera, '--target', target, '--pose',
                            '0.01 0.005 0.2 0 0 0 1', '--out', out], check=True, stdout=subprocess.DEVNULL)
            self.images[target] = out
        help_text = subprocess.run([self.tool('handeye_calibrate'), '--help'], stdout=subprocess.PIPE).stdout.decode()
        self.calibrate_flags = sorted(set(re.findall(r'^\s+(?:-\w, )?(--[a-z][a-z0-9-]*)', help_text, re.M)) -
                                      {'--help', '--samples', '--output'})
        help_text = subprocess.run([self.tool('handeye_synth'), '--help'], stdout=subprocess.PIPE).stdout.decode()
        self.synth_flags = sorted(set(re.findall(r'^\s+(?:-\w, )?(--[a-z][a-z0-9-]*)', help_text, re.M)) -
                                  {'--help', '--out'})

    def write(self, case_dir, name, text):
        path = os.path.join(case_dir, name)
        with open(path, 'w', errors='surrogateescape') as f:
            f.write(text)
        return path

    def input_file(self, case_dir, name, base, rng):
        """A mutated copy of `base`, or now and then a special file."""
        if rng.random() < 0.08:
            return special_file(case_dir, rng)  # in the case's own folder: cases run at once
        with open(base) as f:
            text = f.read()
        return self.write(case_dir, name, mutate_text(text, rng))

    # Each case returns (command, on_success, names).
    def case_samples(self, rng, case_dir):
        base = rng.choice(self.samples)
        if rng.random() < 0.4:
            with open(base) as f:
                samples = self.write(case_dir, 'samples.yaml', semantic_samples(f.read(), rng))
        else:
            samples = self.input_file(case_dir, 'samples.yaml', base, rng)
        out = os.path.join(case_dir, 'result.yaml')
        extra = rng.choice([[], [], ['--validate', 'false'], ['--method', 'all', '--refine', 'none'],
                            ['--refine', 'motion'], ['--method', 'daniilidis', '--refine', 'none']])
        return ([self.tool('handeye_calibrate'), '--samples', samples, '--output', out] + extra,
                lambda r: check_result_file(out, r.code), [samples])

    def case_config(self, rng, case_dir):
        config = self.input_file(case_dir, 'calibration.yaml', self.config, rng)
        samples = rng.choice(self.samples)
        out = os.path.join(case_dir, 'result.yaml')
        # The error names the settings file, or the samples that its settings cannot calibrate.
        return ([self.tool('handeye_calibrate'), '--samples', samples, '--config', config, '--output', out,
                 '--validate', rng.choice(['true', 'false'])], lambda r: check_result_file(out, r.code),
                [config, samples])

    def case_cli(self, rng, case_dir):
        out = os.path.join(case_dir, 'result.yaml')
        flags = rng.sample(self.calibrate_flags, rng.choice([1, 1, 2, 3]))
        samples = rng.choice(self.samples)
        cmd = [self.tool('handeye_calibrate'), '--samples', samples, '--output', out]
        for f in flags:
            if f == '--verbose':  # a switch
                cmd.append(f)
            else:
                cmd += [f, plausible_value(f, rng) if rng.random() < 0.6 else rng.choice(CLI_VALUES)]
        if rng.random() < 0.05:
            cmd.append(rng.choice(['--unknown-flag', 'stray_positional', '--samples']))
        # The error names the flag, or the file it read (a flag's value, or the samples that a setting cannot
        # calibrate).
        files = [cmd[k + 1] for k in range(5, len(cmd) - 1) if cmd[k] in ('--config', '--ground-truth')]
        names = flags + files + [samples, '--unknown-flag', 'stray_positional', '--samples']
        return cmd, lambda r: check_result_file(out, r.code), names

    def case_synth(self, rng, case_dir):
        out = os.path.join(case_dir, 'samples.yaml')
        truth = os.path.join(case_dir, 'truth.yaml')
        flags = rng.sample(self.synth_flags, rng.choice([1, 2, 3]))
        cmd = [self.tool('handeye_synth'), '--out', out, '--truth', truth, '--poses',
               str(rng.choice([3, 5, 10]))]
        for f in flags:
            if f in ('--stereo', '--pixels', '--verbose'):
                cmd.append(f)
            elif f != '--truth':
                cmd += [f, plausible_value(f, rng) if rng.random() < 0.6 else rng.choice(CLI_VALUES)]

        def ok(r):
            check_samples_file(out)
            check_numbers(load_yaml_file(truth), 'truth')
        return cmd, ok, flags + ['--poses'] + [v for v in cmd[5:] if '/' in v]

    def case_detect(self, rng, case_dir):
        target = rng.choice(self.targets)
        image = self.images[target]
        names = []
        cmd = [self.tool('detect_target')]
        what = rng.choice(['camera', 'target', 'config', 'image', 'image', 'image'])
        camera = self.camera
        if what == 'camera':
            camera = self.input_file(case_dir, 'camera.yaml', self.camera, rng)
            names.append(camera)
        if what == 'target':
            target = self.input_file(case_dir, 'target.yaml', target, rng)
            names.append(target)
        cmd += ['--camera', camera, '--target', target]
        if what == 'config':
            config = self.input_file(case_dir, 'detector.yaml', self.detector_config, rng)
            cmd += ['--config', config]
            names.append(config)
        images = [image]
        if what == 'image':
            images = [self.mutated_image(case_dir, image, rng) for _ in range(rng.choice([1, 2, 3]))] + [image]
            rng.shuffle(images)
            names += images
        cmd += images
        # detect_target exits 1 when an image could not be used, after one entry per image on stdout.
        return cmd, lambda r: check_detections(r.out, images), names, images

    def mutated_image(self, case_dir, image, rng):
        if rng.random() < 0.15:
            return special_file(case_dir, rng)  # in the case's own folder: cases run at once
        with open(image, 'rb') as f:
            data = bytearray(f.read())
        kind = rng.choice(['dims', 'dims', 'truncate', 'flip', 'junk'])
        if kind == 'dims' and data[:8] == b'\x89PNG\r\n\x1a\n':
            # IHDR width and height (the CRC is left wrong, or fixed, at random).
            w, h = rng.choice([(100000, 100000), (65535, 1), (1, 65535), (0, 0), (40000, 40000), (641, 480),
                               (2 ** 31 - 1, 2 ** 31 - 1)])
            data[16:20], data[20:24] = w.to_bytes(4, 'big'), h.to_bytes(4, 'big')
            if rng.random() < 0.7:
                import zlib
                data[29:33] = (zlib.crc32(bytes(data[12:29])) & 0xffffffff).to_bytes(4, 'big')
        elif kind == 'truncate':
            data = data[:rng.randrange(len(data))]
        elif kind == 'flip':
            for _ in range(rng.randrange(1, 20)):
                data[rng.randrange(len(data))] = rng.randrange(256)
        else:
            data = bytearray(rng.randrange(256) for _ in range(rng.randrange(1, 5000)))
        path = os.path.join(case_dir, 'image_%d.png' % rng.randrange(10 ** 9))
        with open(path, 'wb') as f:
            f.write(bytes(data))
        return path

    def judge_detect(self, run, on_success, names, images):
        """detect_target prints one entry per image even when some could not be used (exit 1 then); a bad camera,
        target or settings file is one line on stderr and no entry."""
        if run.code == 1 and run.out.strip():
            check_detections(run.out, images)
            lines = [ln for ln in run.err.split('\n') if ln.strip()]
            if len(lines) != 1:
                raise Failure('exit 1 with %d lines on stderr: %r' % (len(lines), run.err[:600]))
            return 'error'
        return judge(run, on_success, names)

    def run_case(self, kind, seed, i):
        """One case: its outcome ('ok', 'error') or a Failure's report."""
        rng = random.Random('%d/%s/%d' % (seed, kind, i))
        case_dir = os.path.join(self.work, '%s_%d' % (kind, i))
        os.makedirs(case_dir)
        made = getattr(self, 'case_' + kind)(rng, case_dir)
        run = Run(made[0], self.args.timeout)
        try:
            if kind == 'detect':
                result = self.judge_detect(run, made[1], made[2], made[3])
            else:
                result = judge(run, made[1], made[2])
            shutil.rmtree(case_dir, ignore_errors=True)
            return result, None
        except Failure as e:
            kept = os.path.join(self.args.keep_dir, '%s_%d' % (kind, i)) if self.args.keep_dir else case_dir
            if self.args.keep_dir:
                shutil.rmtree(kept, ignore_errors=True)
                shutil.copytree(case_dir, kept)
            return 'fail', ('%s case %d: %s\n    command: %s\n    stderr: %s\n    inputs kept in %s' %
                            (kind, i, e, ' '.join(run.cmd), run.err.strip()[:400], kept))

    def run_kind(self, kind, cases):
        # Each case draws from its own seed, so running them on several workers changes nothing but the time; the
        # failures are reported in case order.
        seed = self.args.seed * 7919 + sum(ord(c) for c in kind)
        t0 = time.time()
        outcome = {'ok': 0, 'contradicted': 0, 'error': 0, 'fail': 0}
        with concurrent.futures.ThreadPoolExecutor(max_workers=self.args.jobs) as pool:
            results = list(pool.map(lambda i: self.run_case(kind, seed, i), range(cases)))
        for result, failure in results:
            outcome[result] += 1
            if failure:
                self.failures.append(failure)
        self.counts[kind] = outcome
        self.seconds[kind] = time.time() - t0

    def cleanup(self):
        if not self.failures or self.args.keep_dir:
            shutil.rmtree(self.work, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument('--bin-dir', required=True, help='directory of the built tools')
    ap.add_argument('--package-dir', required=True, help='the package source (config/, test/data/)')
    ap.add_argument('--cases', type=int, default=200, help='cases of each kind (default 200)')
    ap.add_argument('--seed', type=int, default=1, help='base seed (default 1)')
    ap.add_argument('--kinds', default='samples,config,cli,synth,detect', help='comma-separated kinds')
    ap.add_argument('--timeout', type=float, default=60.0, help='time limit of one run, s (default 60)')
    ap.add_argument('--keep-dir', help='copy the inputs of failing cases here')
    ap.add_argument('--jobs', type=int, default=os.cpu_count() or 1,
                    help='cases run at once (default: the number of processors); the results do not depend on it')
    args = ap.parse_args()
    if args.jobs < 1:
        ap.error('--jobs must be at least 1')
    for d in (args.bin_dir, args.package_dir):
        if not os.path.isdir(d):
            ap.error('%s: not a directory' % d)
    fuzzer = Fuzzer(args)
    t0 = time.time()
    try:
        for kind in args.kinds.split(','):
            fuzzer.run_kind(kind, args.cases)
    finally:
        fuzzer.cleanup()
    total = sum(sum(c.values()) for c in fuzzer.counts.values())
    for kind, c in fuzzer.counts.items():
        print('%-8s %5d cases: %5d exit 0 with a valid result, %5d exit 3 with a diagnosed one, %5d one-line errors, '
              '%d failures; %.1f s' % (kind, sum(c.values()), c['ok'], c['contradicted'], c['error'], c['fail'],
                                       fuzzer.seconds[kind]))
    print('%d cases, %d failures, seed %d, %.1f s' % (total, len(fuzzer.failures), args.seed, time.time() - t0))
    for f in fuzzer.failures:
        print('FAIL ' + f)
    return 1 if fuzzer.failures else 0


if __name__ == '__main__':
    sys.exit(main())
