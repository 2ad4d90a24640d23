# SPDX-License-Identifier: GPL-3.0-or-later
"""Hormodular from Python: load robots, simulate them with the hormone controller or an open-loop
gait, run the hormone protocol alone, evaluate batches of genotypes for your own optimiser, evolve.

Every option is the CLI's (``comm_period=0.05`` is ``--comm-period 0.05``) with the CLI's ranges
and messages; every report is the CLI's JSON (``simulate --json``, ``discover --json``,
``inspect --json``) as a dict. Errors raise :class:`hormodular.Error` with the CLI's message.
"""
import json
import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._core import Error

__all__ = ["Error", "Robot", "SimulationResult", "load_robot", "simulate", "discover", "evaluate", "evolve",
           "genotype_dimension", "__version__"]
__version__ = _core.version


def _path(value):
    return os.fspath(value)


def _warn(notes):
    for note in notes:
        warnings.warn(note, stacklevel=3)


def _flags(options):
    """{"comm_period": 0.05, "open_loop": True} -> ["--comm-period", "0.05", "--open-loop"]."""
    flags = []
    for name, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + name.replace("_", "-")
        if value is True:
            flags.append(flag)
        elif isinstance(value, (list, tuple)):
            for v in value:
                flags += [flag, _text(v)]
        else:
            flags += [flag, _text(value)]
    return flags


def _flag_value(name, value):
    """A True/False argument: refuses what only looks like one ("no" would be true in Python)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, not {value!r}")
    return bool(value)


def _text(value):
    if isinstance(value, (float, np.floating)):
        return repr(float(value))  # the shortest text that reads back as the same double
    return os.fspath(value) if isinstance(value, os.PathLike) else str(value)


@dataclass(frozen=True)
class Robot:
    """A validated robot file: what ``hormodular inspect --json`` prints, as plain Python types."""

    path: str
    name: str
    modules: list = field(repr=False)  # dicts: index, local_id, orientation, used_connectors, connections

    @property
    def local_ids(self):
        return [m["local_id"] for m in self.modules]

    @property
    def connections(self):
        """(module, connector, other module, its connector, rotation) for every bolted pair, once."""
        pairs = []
        for m in self.modules:
            for c in m["connections"]:
                if (m["index"], c["connector"]) < (c["module"], c["remote_connector"]):
                    pairs.append((m["index"], c["connector"], c["module"], c["remote_connector"], c["rotation"]))
        return pairs

    def to_mjcf(self, **settings):
        """The MuJoCo model (MJCF text) for these settings (dt=…, friction=…, as the CLI's flags)."""
        return _core.mjcf(self.path, _flags(settings))


def load_robot(path):
    """Loads and validates a robot file; raises Error naming file:line when it is wrong."""
    text, notes = _core.robot_json(_path(path))
    _warn(notes)
    data = json.loads(text)
    return Robot(path=_path(path), name=data["name"], modules=data["modules"])


def genotype_dimension(robot):
    """D = 3 × modules + 1: A, O, Φ per module index, then f (a genotype file's layout)."""
    return 3 * len(_robot(robot).modules) + 1


def _robot(robot):
    return robot if isinstance(robot, Robot) else load_robot(robot)


def _robot_path(robot):
    return robot.path if isinstance(robot, Robot) else _path(robot)


def _genotype_text(genotype):
    """A genotype file's text from an array of 3 × modules + 1 genes."""
    genes = np.asarray(genotype, dtype=float)
    if genes.ndim != 1:
        raise ValueError(f"genotype: expected one row of 3 × modules + 1 genes, got an array of shape {genes.shape} "
                         "(for a batch use evaluate())")
    if genes.size < 1 or (genes.size - 1) % 3:
        raise Error(f"genotype: expected 3 × modules + 1 genes (A O Phi per module, then f), got {genes.size}")
    rows = [" ".join(repr(float(g)) for g in genes[i:i + 3]) for i in range(0, genes.size - 1, 3)]
    return "\n".join(rows + [repr(float(genes[-1]))]) + "\n"


@dataclass(frozen=True)
class SimulationResult:
    """A run's report (``simulate --json``) and, when sampled, its trajectory."""

    report: dict = field(repr=False)
    time: np.ndarray = field(default=None, repr=False)         # s, shape (N,)
    centre: np.ndarray = field(default=None, repr=False)       # m, shape (N, 3): the centre of mass
    joint_angles: np.ndarray = field(default=None, repr=False)  # degrees, shape (N, modules)

    @property
    def distance(self):
        return self.report["distance_m"]

    @property
    def speed(self):
        return self.report["speed_cm_s"]


def simulate(robot, genotype=None, *, gaits=None, time=30.0, sample_period=0.01, **options):
    """Simulates the robot in MuJoCo.

    With ``genotype`` (an array of 3 × modules + 1 genes, or a genotype file) the modules run it
    open loop by module index; without, they run the hormone controller with the gait folder
    ``gaits`` (or the robot file's). Other options are the CLI's: ``comm_period``,
    ``control_period``, ``protocol``, ``gait_model`` (``"cpg"``), ``no_default_gait``, ``imu_noise``,
    ``seed``, ``frequency``, ``physics``, ``loss``, ``drift_ppm``, ``random_phase``,
    ``settings`` (a JSON file), ``dt``, ``friction``, ``torque_limit`` … ``sample_period=None``
    skips the trajectory.
    """
    if time is None:
        raise TypeError("time must be the simulated seconds (a number), not None")
    flags = [_robot_path(robot)] + _flags(dict(gaits=gaits, time=time, **options))
    text = ""
    if isinstance(genotype, (str, os.PathLike)):
        flags += ["--open-loop", "--params", _path(genotype)]  # errors name the file
    elif genotype is not None:
        text = _genotype_text(genotype)
    run = _core.simulate(flags, text, sample_period)
    _warn(run.notes)
    report = json.loads(run.report)
    if run.trajectory is None:
        return SimulationResult(report)
    return SimulationResult(report, *run.trajectory)


def discover(robot, protocol=None, gaits=None):
    """Runs the hormone protocol alone (no physics): what ``hormodular discover --json`` prints."""
    text, notes = _core.discover(_robot_path(robot), protocol or "", _path(gaits) if gaits else "")
    _warn(notes)
    return json.loads(text)


def evaluate(robot, genotypes, eval_time=30.0, workers=1, **settings):
    """Speeds in cm/s of a batch of open-loop genotypes (an N × D array, D = 3 × modules + 1),
    simulated on ``workers`` C++ threads with the GIL released; the same numbers for any number of
    workers. ``settings`` as in :func:`simulate` (dt, friction, physics …)."""
    batch = np.asarray(genotypes, dtype=float)
    if batch.ndim == 1:
        batch = batch[np.newaxis, :]
    if batch.ndim != 2:
        raise ValueError(f"genotypes: expected an N × D array (D = 3 × modules + 1), got shape {batch.shape}")
    return _core.evaluate(_robot_path(robot), batch, float(eval_time), float(workers), _flags(settings))


def evolve(robot, out, *, algorithm="de", population=40, generations=16, eval_time=30.0, seed=1, workers=1,
           protocol="tree", bounds=None, force=False, progress=None, gait_model="sinusoid", loss=0.0,
           latency_ms=0.0, drift_ppm=0.0, random_phase=False, **settings):
    """Evolves a gait into the run folder ``out`` (as ``hormodular evolve``: log, checkpoint, gait
    tables keyed for the protocol). ``progress(record)`` is called after every generation with a
    dict: generation, evaluations, best_cm_s, mean_cm_s, worst_cm_s, elapsed_s. ``gait_model="cpg"``
    evolves coupled oscillators (a coupling K per key, bounds ``"K=min:max"``); with it, or with
    ``loss``, ``latency_ms``, ``drift_ppm`` or ``random_phase``, every candidate runs the hormone
    controller on that transport. Returns the folder, the best speed, the best genotype (a genotype
    file's text) and the log."""
    if not isinstance(gait_model, str):
        raise TypeError(f"gait_model must be a gait model's name, not {gait_model!r}")
    return _core.evolve(_robot_path(robot), _path(out), algorithm, float(population), float(generations),
                        float(eval_time), float(seed), float(workers), protocol or "", bounds or "",
                        _flag_value("force", force),
                        _flags(settings), progress, gait_model, float(loss), float(latency_ms), float(drift_ppm),
                        _flag_value("random_phase", random_phase))
