# SPDX-License-Identifier: GPL-3.0-or-later
"""Batches of genotypes for your own optimiser, and evolution (``hormodular evolve``)."""
import inspect
import os

import numpy as np

from . import _core
from ._core import Error
from ._values import _as_float, _float_array, _is_number, _path
from .genotypes import _genes_of_text
from .robots import Robot, _robot
from .settings import _settings_dict, _terrain_list


def evaluate(robot=None, genotypes=None, eval_time=30.0, workers=1, settings=None, terrain=None, *, pairs=None,
             gait_model="sinusoid", protocol="tree"):
    """Speeds in cm/s of a batch of genotypes, simulated on ``workers`` C++ threads with the GIL
    released; the same numbers for any number of workers. ``evaluate(robot, genotypes)``: an N × D
    array of one robot's genotypes (D = 3 × modules + 1: per module A O Φ, then f).
    ``evaluate(pairs=[(robot, genotype), …])``: one genotype each for robots of different bodies,
    the speeds in the order given (an empty list gives an empty array); a robot given twice (the same
    or an equal robot, or the same path) is compiled once. Each robot's compiled model is kept for
    the next call with the same settings.

    ``gait_model``: a registered gait model (``hormodular.gait_models()``). The sinusoid (the
    default) runs open loop; any other runs every genotype through the hormone controller, keyed by
    ``protocol``'s keys, as ``evolve(..., gait_model=...)`` evaluates its candidates. Its genotype is
    what evolve's ``best_genotype`` and :func:`load_genotype` give: per module A O Φ and the model's
    columns (``"cpg"``: A O Φ K), then f; modules that share a key must have the same parameters.
    Ctrl-C stops it between evaluations (KeyboardInterrupt)."""
    if not _is_number(eval_time):
        raise TypeError(f"eval_time must be a number, not {eval_time!r}")
    for name, value in (("gait_model", gait_model), ("protocol", protocol)):
        if not isinstance(value, str):
            raise TypeError(f"{name} must be a registered {name.replace('_', ' ')}'s name (str), not {value!r}")
        if not value:
            raise ValueError(f"{name}: the value is empty (give one, or leave it out)")
    if pairs is None:
        if isinstance(robot, (list, tuple)):
            raise TypeError(f"robot must be a Robot or a robot file's path, not {robot!r} (for several robots give "
                            "pairs=[(robot, genotype), ...])")
        if robot is None or genotypes is None:
            raise TypeError("evaluate() needs a robot and its genotypes, or pairs=[(robot, genotype), ...]")
        robot = _robot(robot)
        batch = _float_array(genotypes, "genotypes")
        if batch.ndim == 1:
            batch = batch[np.newaxis, :]
        if batch.ndim != 2:
            raise ValueError(f"genotypes: expected an N × D array (D = 3 × modules + 1), got shape {batch.shape}")
        groups = [(robot._handle, batch, "genotypes")]
    else:
        if robot is not None or genotypes is not None:
            raise TypeError("evaluate(): give a robot and its genotypes, or pairs=[(robot, genotype), ...], not both")
        groups = _pair_groups(pairs)
    return _core.evaluate(groups, _as_float(eval_time), workers, _settings_dict(settings, terrain), gait_model,
                          protocol)


def _pair_groups(pairs):
    """evaluate's pairs as groups of one genotype each, equal robots sharing one handle (one compiled model)."""
    if not isinstance(pairs, (list, tuple)):
        raise TypeError(f"pairs must be a list of (robot, genotype) pairs, not {pairs!r}")
    by_path, robots, groups = {}, {}, []
    for i, pair in enumerate(pairs):
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise TypeError(f"pairs[{i}] must be a (robot, genotype) pair, not {pair!r}")
        robot, genotype = pair
        if not isinstance(robot, (Robot, str, os.PathLike)):
            raise TypeError(f"pairs[{i}]: the robot must be a Robot or a robot file's path, not {robot!r}")
        if not isinstance(robot, Robot):
            path = os.fspath(robot)
            robot = by_path[path] = by_path.get(path) or Robot.from_file(path)
        robot = robots.setdefault(robot, robot)
        genes = _float_array(genotype, f"pairs[{i}] genotype")
        if genes.ndim != 1:
            raise ValueError(f"pairs[{i}]: expected one genotype (a row of genes), got an array of shape {genes.shape}")
        groups.append((robot._handle, genes, f"pairs[{i}]"))
    return groups


def evolve(robot=None, out=None, *, resume=None, algorithm=None, population=40, generations=16, eval_time=30.0,
           seed=1, workers=1, protocol="tree", bounds=None, force=False, progress=None, gait_model="sinusoid",
           loss=0.0, duplicate=0.0, latency_ms=0.0, drift_ppm=0.0, random_phase=False, settings=None, terrain=None,
           aggregate="mean", terrain_seeds=None, fitness="speed", objectives=None):
    """Evolves a gait into the run folder ``out`` (as ``hormodular evolve``, whose options these
    are: log, checkpoint, gait tables keyed for the protocol). ``progress(record)`` is called after
    every generation with a dict: generation, evaluations, best_cm_s, median_cm_s, mean_cm_s,
    worst_cm_s, elapsed_s. ``gait_model="cpg"`` evolves coupled oscillators (a coupling K per key,
    bounds ``"K=min:max"``); with it, or with ``loss``, ``duplicate``, ``latency_ms``, ``drift_ppm``
    or ``random_phase``, every candidate runs the hormone controller on that transport. The robot
    must come from a file (the run folder names it). Ctrl-C stops it within an evaluation
    (KeyboardInterrupt); ``evolve(resume=DIR)`` (or ``hormodular evolve --resume DIR``) continues
    the run from its last generation, with only ``workers`` and ``progress`` of its own (and
    ``robot``, where the robot file is now). ``terrain``: a spec or a list of them (every candidate
    walks on each; fitness the mean, or ``aggregate="min"``), ``terrain_seeds=K`` draws K grounds of
    each rough one. ``fitness``: what a candidate is worth, a registered measure's spec
    (``hormodular.fitness_measures()``; default ``"speed"``). ``objectives``: several measures at
    once (``"speed,cost-of-transport"`` or a list of specs): the run evolves their Pareto front
    (``front.csv``, ``front/``; ``algorithm`` then defaults to ``"nsga2"``, else ``"de"``). Returns a dict: ``folder``, ``best_speed_cm_s`` (the best score in
    the fitness's unit, the first objective's with several), ``generations``,
    ``evaluations``, ``best_genotype`` (its genes as an array, the folder's best.genotype: per
    module A O Φ and the gait model's columns, then f), ``log`` and ``files`` (what the folder
    holds); with ``objectives`` also ``front`` (front.csv's members: ``member``, each objective's
    score by its spec, ``gaits``) and ``hypervolume``. The CLI's pictures are not drawn: ``hormodular plot DIR -o DIR`` draws fitness.png,
    :func:`render` a video of the best genotype."""
    if resume is None and (robot is None or out is None):
        raise TypeError("evolve() needs a robot and out=DIR for a new run, or resume=DIR")
    robot_file = None
    if robot is not None:
        robot = _robot(robot)
        if robot.path is None:
            raise Error("evolve: the run folder names its robot file; write the robot with robot.to_xml() to a "
                        "file and use Robot.from_file(path)")
        robot_file = robot.path
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a function of one record, not {progress!r}")
    options = dict(algorithm=algorithm, population=population, generations=generations, eval_time=eval_time,
                   seed=seed, protocol=protocol, bounds=bounds, force=force, gait_model=gait_model, loss=loss,
                   duplicate=duplicate, latency_ms=latency_ms, drift_ppm=drift_ppm, random_phase=random_phase,
                   settings=settings, terrain=terrain, aggregate=aggregate, terrain_seeds=terrain_seeds,
                   fitness=fitness, objectives=objectives)
    defaults = inspect.signature(evolve).parameters
    changed = [name for name, value in options.items() if value is not defaults[name].default
               and (type(value) is not type(defaults[name].default) or value != defaults[name].default)]
    options.update(robot=robot_file, out=None if out is None else _path(out, "out"),
                   resume=None if resume is None else _path(resume, "resume"), workers=workers,
                   settings=_settings_dict(settings), terrains=_terrain_list(terrain))
    del options["terrain"]
    if isinstance(objectives, (list, tuple)):
        if not all(isinstance(o, str) for o in objectives):
            raise TypeError(f"objectives must be fitness specs (str), not {objectives!r}")
        options["objectives"] = ",".join(objectives)
    elif objectives is not None and not isinstance(objectives, str):
        raise TypeError(f"objectives must be a string of specs or a list of them, not {objectives!r}")
    result = _core.evolve(options, changed, progress)
    result["best_genotype"] = _genes_of_text(result["best_genotype"])
    return result
