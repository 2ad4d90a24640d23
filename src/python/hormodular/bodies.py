# SPDX-License-Identifier: GPL-3.0-or-later
"""Body evolution (``hormodular evolve-body``, docs/bodies.md): run one, read its database."""
import json
import os
from dataclasses import dataclass
from urllib.parse import quote

import numpy as np

from . import _core
from ._core import Error
from ._values import _as_float, _is_bool, _is_number, _path
from .studies import _table, _to_pandas

_TABLES = ("bodies", "batches", "archive")
_DEFAULTS = {"algorithm": "generational", "bodies": 100, "population": 10, "batch": 10, "crossover": 0.2,
             "modules": (2, 12), "max_depth": 12, "seed": 1, "start": (), "descriptors": ("modules", "limbs"),
             "inner_algorithm": "de", "inner_budget": 60, "inner_population": 10, "eval_time": 10.0,
             "gait_model": "cpg", "inheritance": "none", "module": None, "fitness": "speed"}
_WORDS = ("algorithm", "inner_algorithm", "gait_model", "inheritance", "fitness")
_NUMBERS = ("bodies", "population", "batch", "crossover", "max_depth", "seed", "inner_budget", "inner_population",
            "eval_time")


@dataclass(frozen=True)
class BodyTables:
    """What a body-evolution run holds (docs/bodies.md): ``run`` (run.json, the options it was
    started with, as a dict) and the tables of its bodies.sqlite, each a numpy structured array with
    the database's columns: ``bodies`` (every body: its lineage — ``parent`` and ``other_parent``
    are 0 for none —, robot file text, module, limb and depth counts, score in cm/s (NaN for a
    failed body), its gait as JSON text), ``batches`` (the log) and ``archive``
    (the MAP-Elites map: x, y, body). :meth:`robot_file` and :meth:`gait_folder` name a body's
    files; :meth:`to_pandas` gives the tables as pandas DataFrames."""

    folder: str
    run: dict
    bodies: np.ndarray
    batches: np.ndarray
    archive: np.ndarray

    def robot_file(self, body):
        """The robot file of body ``body`` (its id, from 1): ``simulate`` walks it with its gait."""
        return os.path.join(self.folder, "bodies", f"B{int(body)}.xml")

    def gait_folder(self, body):
        """The gait folder of body ``body``."""
        return os.path.join(self.folder, "bodies", f"B{int(body)}")

    def best(self):
        """The id of the best body evaluated (None when none succeeded)."""
        ok = self.bodies[self.bodies["ok"] == 1]
        if len(ok) == 0:
            return None
        return int(ok["id"][np.argmax(ok["score"])])

    def to_pandas(self):
        """The tables as pandas DataFrames, by name (``bodies``, ``batches``, ``archive``). Needs
        pandas (Debian's python3-pandas), which ``import hormodular`` does not."""
        return _to_pandas(self, _TABLES, "BodyTables.to_pandas()")

def load_bodies(folder):
    """The body-evolution run in ``folder`` (its run.json and bodies.sqlite) as :class:`BodyTables`.
    Read only: the run may be going on. Raises :class:`Error` for a folder without a run."""
    import sqlite3
    folder = _path(folder, "folder")
    file = os.path.join(folder, "bodies.sqlite")
    run_file = os.path.join(folder, "run.json")
    if not os.path.isfile(file) or not os.path.isfile(run_file):
        raise Error(f"{folder}: holds no body-evolution run (no run.json and bodies.sqlite)")
    try:
        with open(run_file, encoding="utf-8") as f:
            run = json.load(f)
    except (OSError, ValueError) as e:
        raise Error(f"{run_file}: not a body-evolution run.json ({e})") from None
    try:
        connection = sqlite3.connect(f"file:{quote(os.path.abspath(file))}?mode=ro", uri=True)
        try:
            if connection.execute("PRAGMA user_version").fetchone()[0] != 1:
                raise Error(f"{file}: not a body-evolution database of this version (schema 1)")
            tables = {t: _table(connection, t, null_integer=0) for t in _TABLES}  # parent 0: none
        finally:
            connection.close()
    except sqlite3.DatabaseError as e:
        raise Error(f"{file}: not a body-evolution database ({e})") from None
    return BodyTables(folder, run, **tables)


def _same(value, default):
    try:
        return bool(np.all(np.asarray(value, dtype=object) == np.asarray(default, dtype=object))) and \
            np.shape(value) == np.shape(default)
    except (TypeError, ValueError):
        return False


def _options(given):
    options = dict(_DEFAULTS)
    options.update(given)
    for name in _WORDS:
        if not isinstance(options[name], str):
            raise TypeError(f"{name} must be a name (str), not {options[name]!r}")
    if options["module"] is not None and not isinstance(options["module"], str):
        raise TypeError(f"module must be a module's name (str) or None, not {options['module']!r}")
    for name in _NUMBERS:
        if not _is_number(options[name]):
            raise TypeError(f"{name} must be a number, not {options[name]!r}")
        options[name] = _as_float(options[name])
    modules = options["modules"]
    if (isinstance(modules, (str, bytes)) or not hasattr(modules, "__len__") or len(modules) != 2
            or not all(_is_number(m) for m in modules)):
        raise TypeError(f"modules must be (MIN, MAX), two whole numbers, not {modules!r}")
    options["modules"] = (_as_float(modules[0]), _as_float(modules[1]))
    start = options["start"]
    if isinstance(start, (str, os.PathLike)):
        start = [start]
    options["start"] = [_path(s, "start") for s in start]
    descriptors = options["descriptors"]
    if isinstance(descriptors, str) or not all(isinstance(d, str) for d in descriptors):
        raise TypeError(f"descriptors must be two names, e.g. ('modules', 'limbs'), not {descriptors!r}")
    options["descriptors"] = list(descriptors)
    return options


def evolve_body(out=None, *, resume=None, workers=None, progress=None, algorithm="generational", bodies=100,
                population=10, batch=10, crossover=0.2, modules=(2, 12), max_depth=12, seed=1, start=(),
                descriptors=("modules", "limbs"), inner_algorithm="de", inner_budget=60, inner_population=10,
                eval_time=10.0, gait_model="cpg", inheritance="none", module=None, fitness="speed"):
    """Evolves bodies and their gaits together into the run folder ``out``, as ``hormodular
    evolve-body --out OUT`` does (docs/bodies.md), and returns its :class:`BodyTables`. The
    options are the CLI's, in Python's spelling, with its defaults and checks: ``algorithm``
    (``"generational"`` or ``"map-elites"``), ``bodies``, ``population``, ``batch``, ``crossover``,
    ``modules=(MIN, MAX)``, ``max_depth``, ``seed``, ``start`` (robot files: ``--from``),
    ``descriptors=(A, B)``, ``inner_algorithm``, ``inner_budget``, ``inner_population``,
    ``eval_time``, ``gait_model``, ``inheritance`` (``"none"`` or ``"lamarckian"``), ``module`` and
    ``fitness`` (a higher-is-better measure of :func:`fitness_measures`). ``resume=DIR`` continues a stopped run instead (no other option then). ``workers``: threads,
    one body each (None: every core); the result does not depend on it. ``progress(record)`` is
    called after every body with a dict: ``bodies_done``, ``bodies``, ``best_cm_s``, ``elapsed_s``,
    ``eta_s``. Ctrl-C stops it once the bodies being evaluated finish (KeyboardInterrupt), the
    folder ready for ``resume=``."""
    given = dict(algorithm=algorithm, bodies=bodies, population=population, batch=batch, crossover=crossover,
                 modules=modules, max_depth=max_depth, seed=seed, start=start, descriptors=descriptors,
                 inner_algorithm=inner_algorithm, inner_budget=inner_budget, inner_population=inner_population,
                 eval_time=eval_time, gait_model=gait_model, inheritance=inheritance, module=module,
                 fitness=fitness)
    if (out is None) == (resume is None):
        raise TypeError("give out=DIR for a new run, or resume=DIR (one of them)")
    changed = [name for name, value in given.items() if not _same(value, _DEFAULTS[name])]
    if resume is not None and changed:
        name = changed[0]
        raise Error(f"{name}: the run in {resume} keeps what it was started with (run.json); resume= continues it "
                    f"as it is: drop {name}")
    if workers is not None and (not _is_number(workers) or _is_bool(workers)):
        raise TypeError(f"workers must be a whole number (int), or None for every core, not {workers!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a function of one record, not {progress!r}")
    folder = _path(out if resume is None else resume, "out" if resume is None else "resume")
    _core.run_body_evolution(folder if resume is None else "", folder if resume is not None else "",
                             _options(given), None if workers is None else _as_float(workers), progress)
    return load_bodies(folder)
