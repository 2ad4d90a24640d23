# SPDX-License-Identifier: GPL-3.0-or-later
"""Runs: simulate, discover and render (the CLI's subcommands of the same names)."""
import os
import warnings

import numpy as np

from . import _core
from ._values import _known, _path, _warn
from .genotypes import _genotype_text
from .registries import _with_registry_names
from .reports import HORMONE_DTYPE, DiscoveryReport, ModuleStatus, RenderReport, SimulationReport
from .robots import _robot
from .settings import _settings_dict


def _run_options(robot, genotype, controller, program, settings, terrain, options):
    if not isinstance(program, (type(None), type, str)):
        raise TypeError(f"program must be a ModuleProgram class (made once per module), not {program!r}")
    options = dict(options, controller=controller, program=program, settings=_settings_dict(settings, terrain),
                   genotype_file=None, genotype_text=None)
    if isinstance(genotype, (str, os.PathLike)):
        options["genotype_file"] = os.fspath(genotype)
    elif genotype is not None:
        options["genotype_text"] = _genotype_text(genotype)
    if isinstance(options.get("gaits"), (str, os.PathLike)):
        options["gaits"] = os.fspath(options["gaits"])
    return options


@_with_registry_names
def _waypoints(waypoints):
    if waypoints is None or isinstance(waypoints, str):
        return waypoints
    if isinstance(waypoints, os.PathLike):
        return os.fspath(waypoints)
    try:
        return [tuple(float(c) for c in point) for point in waypoints]
    except (TypeError, ValueError):
        raise TypeError(f"waypoints must be a route file or a list of (x, y) in metres, not {waypoints!r}") from None


def simulate(robot, genotype=None, *, controller=None, program=None, gaits=None, time=30.0, sample_period=0.01,
             settings=None, comm_period=_core.default_comm_period, control_period=None, protocol=None,
             gait_model=None, default_gait=True, imu_noise=0.0, seed=1, frequency=None, loss=0.0, duplicate=0.0,
             latency_ms=0.0, drift_ppm=0.0, random_phase=False, threads=False, scenario=None, trace=False,
             terrain=None, emulate_modules=False, fitness=None, waypoints=None, waypoint_radius=0.15):
    """Simulates the robot in MuJoCo and returns a :class:`SimulationReport`.

    What drives the joints:

    - by default the hormone controller: every module discovers the robot and takes its gait from
      the gait folder ``gaits`` (or the robot file's; a list merges several), or runs the default
      gait (``default_gait=False``: holds still);
    - ``genotype``: an open-loop gait by module index (an array of 3 × modules + 1 genes, or a
      genotype file);
    - ``controller``: your function ``f(tick, sensors) -> targets`` (degrees, one per module),
      called every control period (:class:`Tick`, :class:`Sensors`);
    - ``program``: your :class:`ModuleProgram` subclass, run in every module by the hormone
      transport; or ``"firmware"``: the module firmware's C (``--program firmware``);
    - ``emulate_modules=True``: every module on an emulated ATmega2560 of its own running the
      module firmware (``--emulate-modules``; ``report.report["emulated"]`` says what they found).

    The others are the CLI's options: ``time`` (s), ``comm_period``, ``control_period``,
    ``protocol`` ({protocols}), ``gait_model`` ({gait_models}; or ``"rule:FILE"``, a module rule
    every module runs, docs/gaits.md), ``imu_noise`` (degrees),
    ``seed``, ``frequency`` (Hz, for genotype files without one), the concurrent transport
    (``loss``, ``duplicate``, ``latency_ms``, ``drift_ppm``, ``random_phase``), ``threads``,
    ``scenario`` (a file), ``terrain`` (a spec: "slope:10", "rough:0.02:0.25:7", …;
    docs/terrain.md; the kinds: {terrain_kinds}), ``fitness`` (a measure's spec: the report's ``fitness`` gives the run's score
    in it; one of {fitness_measures}, ``hormodular.fitness_measures()``), ``waypoints`` (a route
    file or a list of (x, y) in metres: ``report.waypoints`` says when the centre came within
    ``waypoint_radius`` m of each, in order; docs/tasks.md). ``sample_period=None`` skips the trajectory; ``trace=True`` keeps every
    hormone delivered. Ctrl-C stops it within a second (KeyboardInterrupt).
    """
    robot = _robot(robot)
    options = _run_options(robot, genotype, controller, program, settings, terrain, dict(
        gaits=gaits, time=time, sample_period=sample_period, comm_period=comm_period, control_period=control_period,
        protocol=protocol, gait_model=gait_model, default_gait=default_gait, imu_noise=imu_noise, seed=seed,
        frequency=frequency, loss=loss, duplicate=duplicate, latency_ms=latency_ms, drift_ppm=drift_ppm,
        random_phase=random_phase, threads=threads, scenario=scenario, trace=trace, emulate_modules=emulate_modules,
        fitness=fitness, waypoints=_waypoints(waypoints), waypoint_radius=waypoint_radius))
    run = _core.simulate(robot._handle, options)
    _warn(run["notes"])
    report = run["report"]
    values = _known(SimulationReport, report, skip=("report", "modules", "events", "time", "centre", "joint_angles",
                                                     "hormones"))
    values["modules"] = tuple(ModuleStatus._from(m) for m in report.get("modules", []))
    values["events"] = tuple(report.get("events", []))
    if run["trajectory"] is not None:
        values["time"], values["centre"], values["joint_angles"] = run["trajectory"]
    if "hormones" in run:
        values["hormones"] = np.array(run["hormones"], dtype=HORMONE_DTYPE)
    return SimulationReport(report=report, **values)


def discover(robot, *, protocol=None, gaits=None, gait_model=None, program=None, loss=0.0, duplicate=0.0,
             latency_ms=0.0, drift_ppm=0.0, random_phase=False, seed=1, threads=False, emulate_modules=False):
    """Runs the hormone protocol alone, without physics (``hormodular discover``): what every
    module finds out. ``gait_model="rule:FILE"``: every module's parameters from a module rule
    (no gait folder needed). ``program``: your :class:`ModuleProgram` subclass instead of the protocol's,
    or ``"firmware"`` (the module firmware's C); ``emulate_modules=True`` also runs the firmware on
    one emulated ATmega2560 per module (``report.report["emulated"]``).
    The transport options are :func:`simulate`'s. Returns a :class:`DiscoveryReport`."""
    robot = _robot(robot)
    if not isinstance(program, (type(None), type, str)):
        raise TypeError(f"program must be a ModuleProgram class (made once per module) or \"firmware\", not {program!r}")
    if isinstance(gaits, os.PathLike):
        gaits = os.fspath(gaits)
    run = _core.discover(robot._handle, dict(protocol=protocol, gaits=gaits, gait_model=gait_model, program=program,
                                             loss=loss,
                                             duplicate=duplicate, latency_ms=latency_ms, drift_ppm=drift_ppm,
                                             random_phase=random_phase, seed=seed, threads=threads,
                                             emulate_modules=emulate_modules))
    _warn(run["notes"])
    report = run["report"]
    values = _known(DiscoveryReport, report, skip=("report", "modules"))
    values["modules"] = tuple(ModuleStatus._from(m) for m in report.get("modules", []))
    return DiscoveryReport(report=report, **values)


def render(robot, out, genotype=None, *, controller=None, program=None, gaits=None, time=10.0, size=(640, 480),
           fps=30.0, strip=0, shadows=False, camera_distance=0.6, settings=None,
           comm_period=_core.default_comm_period, control_period=None, protocol=None, gait_model=None, default_gait=True, imu_noise=0.0, seed=1,
           frequency=None, scenario=None, terrain=None):
    """Renders a run offscreen (``hormodular render``): a video (``out`` FILE.mp4 or FILE.gif), a
    folder of PNG frames, or with ``strip=N`` a PNG of N frames of the last gait period. What
    drives the joints and the options are :func:`simulate`'s. Returns a :class:`RenderReport`."""
    robot = _robot(robot)
    if not isinstance(size, (tuple, list)):
        raise TypeError(f"size must be (width, height), not {size!r}")
    options = _run_options(robot, genotype, controller, program, settings, terrain, dict(
        out=_path(out, "out"), gaits=gaits, time=time, size=tuple(size), fps=fps, strip=strip, shadows=shadows,
        camera_distance=camera_distance, comm_period=comm_period, control_period=control_period, protocol=protocol,
        gait_model=gait_model, default_gait=default_gait, imu_noise=imu_noise, seed=seed, frequency=frequency,
        loss=0.0, duplicate=0.0, latency_ms=0.0, drift_ppm=0.0, random_phase=False, threads=False, scenario=scenario))
    result = _core.render(robot._handle, options)
    _warn(result["notes"])
    if result["note"]:
        warnings.warn(result["note"], stacklevel=2)
    return RenderReport(out=options["out"], frames=result["frames"], backend=result["backend"], note=result["note"])
