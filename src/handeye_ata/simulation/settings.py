"""Simulation settings: the profiles of config/simulation, settings files on top of them, --set KEY=VALUE, and
typed access that names the key in every error."""
import copy
import math
import os

import numpy as np
import yaml

from handeye_ata.runtime import package_path
from handeye_ata.transforms import is_pose, pose_from_yaml

DEFAULT_PROFILE = 'ecm'
PROFILE_DIR = os.path.join('config', 'simulation')


class SimulationError(Exception):
    """Bad settings or input files, or a session that cannot be made (one line, naming the file and key)."""


def load_yaml_file(path, what):
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise SimulationError('%s %s: cannot read (%s)' % (what, path, e.strerror))
    except yaml.YAMLError as e:
        raise SimulationError('%s %s: invalid YAML (%s)' % (what, path, e))
    if not isinstance(data, dict):
        raise SimulationError('%s %s: expected a mapping' % (what, path))
    return data


def profile_path(name):
    return package_path(os.path.join(PROFILE_DIR, name + '.yaml'))


def profile_names():
    """The shipped profiles: every config/simulation/NAME.yaml with a `robot` section (the camera files beside them
    have none), sorted."""
    directory = package_path(PROFILE_DIR)
    names = []
    for f in sorted(os.listdir(directory)):
        if f.endswith('.yaml'):
            try:
                data = load_yaml_file(os.path.join(directory, f), 'profile')
            except SimulationError:
                continue
            if isinstance(data.get('robot'), dict):
                names.append(f[:-len('.yaml')])
    return names


def known_keys():
    """Every key of the shipped profiles: a settings file may use any of them (a typo is an error)."""
    keys = {}
    for p in profile_names():
        merge_keys(keys, load_yaml_file(profile_path(p), 'profile'))
    return keys


def merge_keys(into, data):
    for k, v in data.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            merge_keys(into[k], v)
        elif isinstance(v, dict) and k not in into:
            into[k] = {}
            merge_keys(into[k], v)
        else:
            into.setdefault(k, v)


def check_keys(data, known, source, prefix=''):
    for k, v in data.items():
        name = prefix + str(k)
        if k not in known:
            raise SimulationError('%s: unknown key %s' % (source, name))
        if isinstance(v, dict) and isinstance(known[k], dict) and not is_pose(known[k]):
            check_keys(v, known[k], source, name + '.')


def overlay(base, data):
    """`base` with the keys of `data` replaced, mappings merged key by key (a pose is replaced as a whole)."""
    out = copy.deepcopy(base)
    for k, v in data.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict) and not is_pose(v):
            out[k] = overlay(out[k], v)
        else:
            out[k] = v
    return out


def apply_assignment(settings, known, text):
    """`settings` with one --set KEY=VALUE applied (dotted key, YAML value)."""
    if '=' not in text:
        raise SimulationError('--set %s: expected KEY=VALUE' % text)
    key, value = text.split('=', 1)
    try:
        parsed = yaml.safe_load(value)
    except yaml.YAMLError as e:
        raise SimulationError('--set %s: invalid value (%s)' % (text, e))
    node = {}
    cursor = node
    parts = key.split('.')
    for p in parts[:-1]:
        cursor[p] = {}
        cursor = cursor[p]
    cursor[parts[-1]] = parsed
    check_keys(node, known, '--set ' + text)
    return overlay(settings, node)


class Settings(object):
    """Typed access with the key's name in every error."""

    def __init__(self, data, source):
        self.data = data
        self.source = source

    def get(self, key, kind=float, length=None):
        node = self.data
        for p in key.split('.'):
            if not isinstance(node, dict) or p not in node:
                raise SimulationError('%s: %s: missing' % (self.source, key))
            node = node[p]
        try:
            if kind == 'pose':
                return pose_from_yaml(node)
            if length is not None:
                values = [float(x) for x in node]
                if len(values) != length:
                    raise ValueError('expected %d numbers' % length)
                return np.array(values)
            if kind == bool:
                if not isinstance(node, bool):
                    raise ValueError('expected true or false')
                return node
            if kind == str:
                return '' if node is None else str(node)
            value = kind(node)
            if kind in (float, int) and not math.isfinite(value):
                raise ValueError('not finite')
            return value
        except (TypeError, ValueError) as e:
            raise SimulationError('%s: %s: %s (got %r)' % (self.source, key, e, node))

    def optional(self, key, default, kind=float, length=None):
        """A key only some profiles have (dvrk_real.yaml documents them); `default` keeps the others' behaviour."""
        node = self.data
        for p in key.split('.'):
            if not isinstance(node, dict) or p not in node:
                return default
            node = node[p]
        return self.get(key, kind, length)

    def choice(self, key, default, choices):
        value = self.optional(key, default, str)
        if value not in choices:
            raise SimulationError('%s: %s: %r (expected %s)' % (self.source, key, value, ' or '.join(choices)))
        return value

    def positive(self, key, kind=float):
        v = self.get(key, kind)
        if v <= 0:
            raise SimulationError('%s: %s: must be positive (got %s)' % (self.source, key, v))
        return v

    def non_negative(self, key, kind=float):
        v = self.get(key, kind)
        if v < 0:
            raise SimulationError('%s: %s: must not be negative (got %s)' % (self.source, key, v))
        return v


def load_settings(profile=DEFAULT_PROFILE, config_files=(), assignments=()):
    """The settings of a profile, with settings files and then KEY=VALUE assignments on top (each checked
    against the known keys); the Settings' source names them all."""
    known = known_keys()
    if profile not in profile_names():
        raise SimulationError('profile %s: no such profile (%s has %s)'
                              % (profile, package_path(PROFILE_DIR), ', '.join(profile_names())))
    source = profile_path(profile)
    data = load_yaml_file(source, 'profile')
    for path in config_files:
        extra = load_yaml_file(path, 'settings file')
        check_keys(extra, known, path)
        data = overlay(data, extra)
        source += ' + ' + path
    for a in assignments:
        data = apply_assignment(data, known, a)
    if assignments:
        source += ' with ' + ', '.join('--set ' + a for a in assignments)
    return Settings(data, source)
