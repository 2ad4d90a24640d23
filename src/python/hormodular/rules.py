# SPDX-License-Identifier: GPL-3.0-or-later
"""Module rules (``--gait-model rule:FILE``, docs/gaits.md "A learned rule"): train one over many
bodies (``hormodular evolve-rule``), read, evaluate and write rule files."""
import csv
import json
import os
from dataclasses import dataclass

import numpy as np

from . import _core
from ._core import Error, Connector
from ._values import _as_float, _float_array, _is_bool, _is_number, _path, _warn, _whole
from .studies import _to_pandas

_DEFAULTS = {"bodies": (), "random_bodies": None, "test_bodies": (), "random_test_bodies": None, "hidden": 6,
             "population": 16, "generations": 40, "seed": 1, "eval_time": 10.0, "sigma": 0.05, "aggregate": "mean",
             "start": None}
_NUMBERS = ("hidden", "population", "generations", "seed", "eval_time", "sigma")
_LOG_COLUMNS = ("generation", "evaluations", "best_cm_s", "mean_cm_s", "worst_cm_s", "median_cm_s", "test_mean_cm_s",
                "test_median_cm_s", "elapsed_s")


class Rule:
    """A module rule: one small network every module evaluates on its place in the tree for its
    amplitude, offset, phase lag to its parent and coupling (docs/gaits.md). ``hidden`` (its hidden
    units), ``parameters`` (its weights as a numpy array, in the rule file's order),
    ``frequency_hz``; :meth:`evaluate` gives a module's outputs, :meth:`to_text` and :meth:`save`
    the rule file (its numbers read back to the same bits)."""

    def __init__(self, hidden, parameters):
        self._hidden = _whole(hidden, "hidden", 0, 32)
        params = _float_array(parameters, "parameters")
        if params.ndim != 1:
            raise TypeError(f"parameters must be a flat array of numbers, not one of shape {params.shape}")
        _core.rule_frequency_hz(self._hidden, params.tolist())  # refuses a wrong size or a weight not finite
        self._parameters = params.copy()
        self._parameters.flags.writeable = False

    @property
    def hidden(self):
        return self._hidden

    @property
    def parameters(self):
        return self._parameters

    @property
    def frequency_hz(self):
        return _core.rule_frequency_hz(self._hidden, self._parameters.tolist())

    @classmethod
    def input_names(cls):
        """The network's inputs in order (what :meth:`evaluate` takes as numbers)."""
        return list(_core.rule_input_names())

    def evaluate(self, place=None, **fields):
        """One module's outputs, a dict: ``amplitude_deg``, ``offset_deg``, ``lag_deg`` (to its
        parent's phase) and ``coupling`` (1/s). ``place`` is the module's place in the tree as keywords
        (or a dict of them): ``root`` (bool), ``children``, ``subtree_height``, ``rest_height``,
        ``parent_connector`` and ``own_connector`` (:class:`Connector`, "front"…, or None),
        ``rotation`` (quarter turns), ``orientation`` ((roll, pitch, yaw) in degrees); or the
        network's inputs themselves, a sequence of ``len(Rule.input_names())`` numbers."""
        if place is not None and fields:
            raise TypeError("give the place as a dict or as keywords, not both")
        if place is None or isinstance(place, dict):
            inputs = _inputs(dict(place or {}, **fields))
        else:
            inputs = _float_array(place, "place")
            if inputs.ndim != 1:
                raise TypeError(f"place must be a dict or {len(self.input_names())} numbers, not {place!r}")
            inputs = inputs.tolist()
        return _core.rule_evaluate(self._hidden, self._parameters.tolist(), inputs)

    def to_text(self, comment=""):
        """The rule file's text; ``comment`` (any lines) goes on top as '#' lines."""
        if not isinstance(comment, str):
            raise TypeError(f"comment must be text (str), not {comment!r}")
        return _core.rule_text(self._hidden, self._parameters.tolist(), comment)

    def save(self, path, comment=""):
        """Writes the rule file to ``path`` (``--gait-model rule:PATH`` runs it)."""
        path = _path(path, "path")
        text = self.to_text(comment)
        try:
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        except OSError as e:
            raise Error(f"{path}: cannot write the rule ({e.strerror})") from None

    def __eq__(self, other):
        return isinstance(other, Rule) and self._hidden == other._hidden and \
            np.array_equal(self._parameters, other._parameters)

    def __repr__(self):
        return f"Rule(hidden={self._hidden}, {len(self._parameters)} weights, {self.frequency_hz:.3g} Hz)"


def _connector(value, name):
    if value is None or isinstance(value, Connector):
        return value
    if isinstance(value, str):
        member = Connector.__members__.get(value.upper())
        if member is None:
            raise Error(f"{name}: \"{value}\" is not a connector (front, right, back or left)")
        return member
    raise TypeError(f"{name} must be a Connector, its name or None, not {value!r}")


def _place_whole(fields, name, default):
    return _whole(fields.get(name, default), name, 0, 1000)


def _inputs(fields):
    known = {"root", "children", "subtree_height", "rest_height", "parent_connector", "own_connector", "rotation",
             "orientation"}
    unknown = sorted(set(fields) - known)
    if unknown:
        raise TypeError(f"{unknown[0]} is not part of a module's place (one of {', '.join(sorted(known))})")
    root = fields.get("root", False)
    if not _is_bool(root):
        raise TypeError(f"root must be True or False, not {root!r}")
    orientation = fields.get("orientation", (0, 0, 0))
    if isinstance(orientation, (str, bytes)) or not hasattr(orientation, "__len__") or len(orientation) != 3:
        raise TypeError(f"orientation must be (roll, pitch, yaw) in degrees, not {orientation!r}")
    angles = []
    for angle in orientation:
        if _is_bool(angle) or not _is_number(angle):
            raise TypeError(f"orientation must be (roll, pitch, yaw), three whole numbers, not {orientation!r}")
        angle = _as_float(angle)
        if not np.isfinite(angle) or angle != int(angle) or abs(angle) > 360:
            raise Error(f"orientation: {angle:g} is not a whole number of degrees in [-360, 360]")
        angles.append(int(angle))
    rotation = _whole(fields.get("rotation", 0), "rotation", 0, 3)
    return _core.rule_inputs(bool(root), _place_whole(fields, "children", 0), _place_whole(fields, "subtree_height", 0),
                             _place_whole(fields, "rest_height", 0),
                             _connector(fields.get("parent_connector"), "parent_connector"),
                             _connector(fields.get("own_connector"), "own_connector"), rotation,
                             tuple(angles))


def load_rule(path=None):
    """The rule in the rule file ``path`` as a :class:`Rule`; without a path, the shipped rule (the
    default gait). Raises :class:`Error` naming the file and line for a file that is not a rule."""
    if path is None:
        return Rule(*_core.rule_parse(_core.shipped_rule_text(), "(the shipped rule)"))
    path = _path(path, "path")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise Error(f"{path}: cannot read the rule ({getattr(e, 'strerror', None) or e})") from None
    hidden, parameters = _core.rule_parse(text, path)
    return Rule(hidden, parameters)


@dataclass(frozen=True)
class RuleRun:
    """A rule-training run (``hormodular evolve-rule``, docs/gaits.md): ``folder``, ``run`` (its
    run.json as a dict), ``best_rule`` (the path of best.rule), ``best`` (that :class:`Rule`),
    ``fitness_cm_s`` (its fitness: the mean, min or median speed over the training bodies) and
    ``log`` (log.csv as a numpy structured array, one row a generation, generation 0 the start rule;
    test columns NaN without test bodies). :meth:`to_pandas` gives the log as a pandas DataFrame."""

    folder: str
    run: dict
    best_rule: str
    best: Rule
    fitness_cm_s: float
    log: np.ndarray

    def to_pandas(self):
        """The log as a pandas DataFrame. Needs pandas (Debian's python3-pandas)."""
        return _to_pandas(self, ("log",), "RuleRun.to_pandas()")["log"]


def load_rule_run(folder):
    """The rule-training run in ``folder`` as a :class:`RuleRun` (read only: it may be going on)."""
    folder = _path(folder, "folder")
    run_file = os.path.join(folder, "run.json")
    if not os.path.isfile(run_file):
        raise Error(f"{folder}: holds no rule-evolution run (no run.json)")
    try:
        with open(run_file, encoding="utf-8") as f:
            run = json.load(f)
        with open(os.path.join(folder, "log.csv"), encoding="utf-8", newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, ValueError) as e:
        raise Error(f"{folder}: not a rule-evolution run ({e})") from None
    dtype = [(c, np.int64) if c in ("generation", "evaluations") else (c, np.float64) for c in _LOG_COLUMNS]
    log = np.array([tuple(int(r[c]) if t == np.int64 else (float(r[c]) if r[c] != "" else np.nan)
                          for c, t in dtype) for r in rows], dtype=dtype)
    best_rule = os.path.join(folder, "best.rule")
    best = load_rule(best_rule)
    fitness = float(np.nanmax(log["best_cm_s"])) if len(log) else float("nan")
    return RuleRun(folder, run, best_rule, best, fitness, log)


def _paths(value, name):
    if isinstance(value, (str, os.PathLike)):
        value = [value]
    if not hasattr(value, "__iter__"):
        raise TypeError(f"{name} must be robot files (paths), not {value!r}")
    return [_path(v, name) for v in value]


def _options(given):
    options = dict(given)
    for name in _NUMBERS:
        if _is_bool(options[name]) or not _is_number(options[name]):
            raise TypeError(f"{name} must be a number, not {options[name]!r}")
        options[name] = _as_float(options[name])
    for name in ("random_bodies", "random_test_bodies"):
        if options[name] is not None and not isinstance(options[name], str):
            raise TypeError(f"{name} must be \"N:MIN:MAX:SEED\" (str) or None, not {options[name]!r}")
    if not isinstance(options["aggregate"], str):
        raise TypeError(f"aggregate must be a name (\"mean\", \"min\" or \"median\"), not {options['aggregate']!r}")
    options["bodies"] = _paths(options["bodies"], "bodies")
    options["test_bodies"] = _paths(options["test_bodies"], "test_bodies")
    if options["start"] is not None:
        options["start"] = _path(options["start"], "start")
    return options


def evolve_rule(out=None, *, resume=None, workers=None, progress=None, force=False, bodies=(), random_bodies=None,
                test_bodies=(), random_test_bodies=None, hidden=6, population=16, generations=40, seed=1,
                eval_time=10.0, sigma=0.05, aggregate="mean", start=None):
    """Trains one module rule over many bodies into the run folder ``out``, as ``hormodular
    evolve-rule --out OUT`` does (docs/gaits.md "A learned rule"), and returns its :class:`RuleRun`.
    The options are the CLI's, in Python's spelling, with its defaults and checks: ``bodies``
    (robot files) and/or ``random_bodies="N:MIN:MAX:SEED"`` (the training set), ``test_bodies``
    and ``random_test_bodies`` (walked by each generation's best, never selected on), ``hidden``,
    ``population``, ``generations``, ``seed``, ``eval_time`` (s a body), ``sigma``, ``aggregate``
    (``"mean"``, ``"min"`` or ``"median"``) and ``start`` (a rule file: ``--from``). ``force``
    replaces an earlier rule run in ``out``. ``resume=DIR`` continues a stopped run instead, as it
    was asked (more ``generations`` allowed, no other option). ``workers``: threads, one body each
    (None: every core); the result does not depend on it. ``progress(record)`` is called after every
    generation with a dict: ``generation``, ``generations``, ``evaluations``, ``best_cm_s``,
    ``mean_cm_s``, ``worst_cm_s``, ``median_cm_s``, ``test_mean_cm_s``, ``test_median_cm_s``,
    ``elapsed_s``. Ctrl-C stops it once the walks in hand finish (KeyboardInterrupt), the folder
    ready for ``resume=``."""
    given = dict(bodies=bodies, random_bodies=random_bodies, test_bodies=test_bodies,
                 random_test_bodies=random_test_bodies, hidden=hidden, population=population, generations=generations,
                 seed=seed, eval_time=eval_time, sigma=sigma, aggregate=aggregate, start=start)
    if (out is None) == (resume is None):
        raise TypeError("give out=DIR for a new run, or resume=DIR (one of them)")
    if workers is not None and (not _is_number(workers) or _is_bool(workers)):
        raise TypeError(f"workers must be a whole number (int), or None for every core, not {workers!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a function of one record, not {progress!r}")
    if not _is_bool(force):
        raise TypeError(f"force must be True or False, not {force!r}")
    folder = _path(out if resume is None else resume, "out" if resume is None else "resume")
    if resume is not None:
        changed = [name for name, value in given.items()
                   if name != "generations" and not _same(value, _DEFAULTS[name])]
        if changed or force:
            name = changed[0] if changed else "force"
            raise Error(f"{name}: the run in {resume} keeps what it was started with (run.json); resume= continues it "
                        f"as it is (more generations allowed): drop {name}")
        options = {"generations": None if generations == _DEFAULTS["generations"] else generations}
        if options["generations"] is not None:
            if _is_bool(generations) or not _is_number(generations):
                raise TypeError(f"generations must be a number, not {generations!r}")
            options["generations"] = _as_float(generations)
        notes = _core.run_rule_evolution("", folder, options, False, None if workers is None else _as_float(workers),
                                         progress)
    else:
        notes = _core.run_rule_evolution(folder, "", _options(given), bool(force),
                                         None if workers is None else _as_float(workers), progress)
    _warn(notes)
    return load_rule_run(folder)


def _same(value, default):
    if isinstance(default, tuple):
        return not isinstance(value, (str, os.PathLike)) and hasattr(value, "__len__") and len(value) == 0
    try:
        return type(value) is type(default) and value == default or (
            _is_number(value) and _is_number(default) and not _is_bool(value) and float(value) == float(default))
    except (TypeError, ValueError):
        return False
