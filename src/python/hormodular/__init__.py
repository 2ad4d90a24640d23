# SPDX-License-Identifier: GPL-3.0-or-later
"""Hormodular from Python: modular robots, their hormone controller, and your own controllers.

Build or load a robot (:class:`Robot`, :class:`RobotBuilder`, :func:`snake`, :func:`random_tree`),
simulate it with the hormone controller, an open-loop genotype, a controller function of yours
or a module program of yours (:func:`simulate`), step a simulation yourself
(:class:`Simulation`), run the hormone protocol alone (:func:`discover`), render
(:func:`render`), evaluate batches of genotypes for your own optimiser (:func:`evaluate`) and
evolve gaits (:func:`evolve`). The options and their ranges are the CLI's (``comm_period`` is
``--comm-period``); a wrong type raises ``TypeError``, a bad value :class:`Error` (a
``ValueError``) with the CLI's message. The Python guide: docs/python.md.
"""
import dataclasses
import enum
import inspect
import operator
import os
import warnings
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import _core
from ._core import (Connector, CustomHormone, Error, HeadHormone, Hormone, HormoneList, LegHormone, ModuleClock,
                    ModuleSensors, PhaseHormone, PingHormone, Port, Ports, Sensors, SubtreeHormone, Tick,
                    TreeHeadHormone)

__all__ = ["Error", "Robot", "RobotBuilder", "Module", "Connection", "snake", "random_tree", "load_robot", "Settings",
           "Role", "ModuleStatus", "SimulationReport", "DiscoveryReport", "RenderReport", "SimulationState",
           "Simulation", "ModuleProgram", "simulate", "discover", "render", "evaluate", "evolve", "default_bounds",
           "save_genotype", "genotype_dimension", "read_ping_links", "local_id_of", "Connector", "Hormone",
           "HormoneList", "Port", "Ports", "ModuleClock", "ModuleSensors", "Tick", "Sensors", "PingHormone",
           "LegHormone", "HeadHormone", "SubtreeHormone", "TreeHeadHormone", "PhaseHormone", "CustomHormone",
           "HORMONE_DTYPE", "StudyTables", "load_study", "__version__"]
__version__ = _core.version


def _warn(notes, stacklevel=3):
    for note in notes:
        warnings.warn(note, stacklevel=stacklevel)


def _path(value, name):
    if isinstance(value, (str, os.PathLike)):
        return os.fspath(value)
    raise TypeError(f"{name} must be a path (str or os.PathLike), not {value!r}")


# ---- Robots.

@dataclass(frozen=True)
class Connection:
    """One bolted pair: ``module``'s ``connector`` to ``other``'s ``other_connector``, mated at
    ``rotation`` quarter turns (seen from ``module``)."""

    module: int
    connector: str
    other: int
    other_connector: str
    rotation: int


@dataclass(frozen=True)
class Module:
    """A module of a robot: its index, the local ID its neighbours give it (docs/spec.md §3.3), its
    orientation (roll, pitch, yaw in degrees) and its connections."""

    index: int
    local_id: int
    orientation: tuple
    connections: tuple


class Robot:
    """A validated robot description: immutable and hashable (equal robots are equal as robot
    files). Make one with :meth:`from_file`, :meth:`from_xml`, :class:`RobotBuilder`,
    :func:`snake` or :func:`random_tree`; a run never reads its file again."""

    __slots__ = ("_handle", "_xml", "_path", "_modules")

    def __init__(self, handle, path=None):
        if not isinstance(handle, _core.RobotHandle):
            raise TypeError("use Robot.from_file(path), Robot.from_xml(text), RobotBuilder, snake() or random_tree()")
        self._handle = handle
        self._path = path
        self._xml = handle.xml("")
        self._modules = tuple(
            Module(index, local_id, tuple(orientation),
                   tuple(Connection(index, c, other, oc, rotation) for c, other, oc, rotation in links))
            for index, local_id, orientation, links in handle.modules())
        _warn(handle.notes)

    @classmethod
    def from_file(cls, path):
        """Reads and validates a robot file; raises :class:`Error` naming file:line when it is wrong."""
        path = _path(path, "path")
        return cls(_core.load_robot(path), path)

    @classmethod
    def from_xml(cls, text, base_dir="."):
        """A robot from robot-file text; relative paths in it (gait folder) are taken from ``base_dir``."""
        if not isinstance(text, str):
            raise TypeError(f"text must be the robot file's text (str), not {text!r}")
        return cls(_core.parse_robot(text, "<xml>", _path(base_dir, "base_dir")))

    @property
    def name(self):
        return self._handle.name

    @property
    def path(self):
        """The file it was read from; None for a robot made in code or from text."""
        return self._path

    @property
    def modules(self):
        """The modules, by index (:class:`Module`)."""
        return self._modules

    @property
    def connections(self):
        """Every bolted pair once (:class:`Connection`), the lower (module, connector) first."""
        return tuple(c for m in self.modules for c in m.connections if (c.module, c.connector) < (c.other, c.other_connector))

    @property
    def local_ids(self):
        return [m.local_id for m in self.modules]

    @property
    def signature(self):
        """The configuration signature the tree protocol gives this robot (an int below 2^64; the
        16 hex digits ``hormodular discover`` prints)."""
        return self._handle.signature()

    def to_xml(self):
        """The robot file's text: every orientation and mating rotation written out."""
        return self._xml

    def to_mjcf(self, settings=None, terrain=None):
        """The MuJoCo model (MJCF text) of this robot with these :class:`Settings`."""
        return _core.mjcf(self._handle, _settings_dict(settings, terrain))

    def __len__(self):
        return self._handle.module_count

    def __eq__(self, other):
        return isinstance(other, Robot) and self._xml == other._xml

    def __hash__(self):
        return hash(self._xml)

    def __repr__(self):
        return f"Robot({self.name!r}, {len(self)} modules)"


def load_robot(path):
    """The same as :meth:`Robot.from_file`."""
    return Robot.from_file(path)


def _robot(robot):
    if isinstance(robot, Robot):
        return robot
    if isinstance(robot, (str, os.PathLike)):
        return Robot.from_file(robot)
    raise TypeError(f"robot must be a Robot or a robot file's path, not {robot!r}")


def _is_bool(value):
    return isinstance(value, (bool, np.bool_))


def _as_whole(value):
    """An int, or any whole number that says so (numpy's integers, an object with __index__) as an
    int; None for anything else (True/False, an array of numbers)."""
    if _is_bool(value) or not hasattr(type(value), "__index__"):
        return None
    try:
        return operator.index(value)
    except TypeError:
        return None


def _is_whole(value):
    return _as_whole(value) is not None


def _is_number(value):
    """A whole number or a float (numpy's floats, an object with __float__); not True/False."""
    if _is_whole(value):
        return True
    if _is_bool(value) or not hasattr(type(value), "__float__") or np.ndim(value) > 0:
        return False  # an array of one number is an array
    try:
        float(value)
    except (TypeError, ValueError):
        return False
    return True


def _whole(value, name, low, high):
    whole = _as_whole(value)
    if whole is None:
        raise TypeError(f"{name} must be a whole number (int), not {value!r}")
    value = whole
    if not low <= value <= high:
        raise Error(f"{name}: {value} is out of range: expected a whole number in [{low}, {high}]")
    return int(value)


def _connector(value, name):
    if isinstance(value, Connector):
        return value
    if isinstance(value, str):
        try:
            return Connector.__members__[value.upper()]
        except KeyError:
            raise Error(f"{name}: \"{value}\" is not a connector (front, right, back or left)") from None
    raise TypeError(f"{name} must be a connector (\"front\" or Connector.FRONT), not {value!r}")


class RobotBuilder:
    """Builds a robot in code, as a robot file would: modules, then connections; orientations may
    be left out where connections place the module (module 0 is 0 0 0 when none has one).

    >>> b = RobotBuilder("L")
    >>> a, c = b.add_module(), b.add_module()
    >>> robot = b.connect(a, "front", c, "back").build()
    """

    def __init__(self, name="robot"):
        if not isinstance(name, str) or not name:
            raise TypeError(f"name must be a non-empty string, not {name!r}")
        self._name = name
        self._modules = []
        self._connections = []

    def add_module(self, orientation=None):
        """Adds a module (orientation: (roll, pitch, yaw) in degrees, multiples of 90, or None);
        returns its index."""
        if orientation is not None:
            if len(orientation) != 3:
                raise TypeError(f"orientation must be (roll, pitch, yaw), not {orientation!r}")
            orientation = tuple(_whole(v, "orientation", -360, 360) for v in orientation)
            if any(v % 90 for v in orientation):
                raise Error(f"orientation {orientation}: each angle must be a multiple of 90 degrees")
        self._modules.append(orientation)
        return len(self._modules) - 1

    def connect(self, module, connector, other, other_connector, rotation=0):
        """Bolts ``module``'s ``connector`` to ``other``'s ``other_connector`` at ``rotation``
        quarter turns (0..3, seen from ``module``); returns the builder."""
        n = len(self._modules)
        module = _whole(module, "module", 0, 10**9)
        other = _whole(other, "other", 0, 10**9)
        for name, index in (("module", module), ("other", other)):
            if index >= n:
                raise Error(f"connect: {name} {index} does not exist: add_module() it first (the builder has "
                            + (f"modules 0..{n - 1})" if n else "no modules yet)"))
        if module == other:
            raise Error(f"connect: module {module} cannot be bolted to itself")
        self._connections.append((module, _connector(connector, "connector"), other,
                                  _connector(other_connector, "other_connector"),
                                  _whole(rotation, "rotation", 0, 3)))
        return self

    def build(self):
        """The validated :class:`Robot`; raises :class:`Error` for overlapping modules, a connector
        used twice, a loop or a robot in pieces."""
        return Robot(_core.build_robot(self._name, list(self._modules), list(self._connections)))


def snake(n):
    """A straight chain of ``n`` modules, front to back."""
    return Robot(_core.snake(n))


def random_tree(n, seed=1):
    """A random tree of ``n`` modules that could be bolted together (no two overlap at rest); the
    same ``seed`` gives the same robot everywhere."""
    return Robot(_core.random_tree(n, seed))


def genotype_dimension(robot):
    """D = 3 × modules + 1: A, O, Φ per module index, then f (a genotype file's layout)."""
    return 3 * len(_robot(robot)) + 1


# ---- Settings.

_DEFAULTS = _core.default_settings()


@dataclass(frozen=True)
class Settings:
    """Physics and servo settings (docs/simulation.md), with their documented defaults.
    The keys are a settings file's. ``torque_limit_nm`` and ``speed_limit_rad_s`` of None are the
    module's servo. :meth:`preset` gives the settings of a named preset (``"round1"``)."""

    module: str = _DEFAULTS["module"]
    timestep_s: float = _DEFAULTS["timestep_s"]
    friction: float = _DEFAULTS["friction"]
    torque_limit_nm: Optional[float] = None
    speed_limit_rad_s: Optional[float] = None
    position_gain: float = _DEFAULTS["position_gain"]
    velocity_gain: float = _DEFAULTS["velocity_gain"]
    armature_kg_m2: float = _DEFAULTS["armature_kg_m2"]
    contact_time_constant_s: float = _DEFAULTS["contact_time_constant_s"]
    contact_damping_ratio: float = _DEFAULTS["contact_damping_ratio"]
    solver_iterations: int = _DEFAULTS["solver_iterations"]
    contact_pairs: str = _DEFAULTS["contact_pairs"]
    servo_loop: str = _DEFAULTS["servo_loop"]

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None and f.default is None:
                continue
            if isinstance(f.default, str):
                ok, what = isinstance(value, str), "a string"
            elif isinstance(f.default, int):
                ok, what = _is_whole(value), "a whole number"
            else:
                ok, what = _is_number(value), "a number"
            if not ok:
                raise TypeError(f"Settings.{f.name} must be {what}, not {value!r}")
        _core.check_settings(_settings_fields(self))

    @classmethod
    def preset(cls, name):
        """The settings of a physics preset: "default" or "round1"."""
        values = _core.default_settings(name)
        module = _core.default_settings()  # the servo limits of the preset's module stay the module's
        for key in ("torque_limit_nm", "speed_limit_rad_s"):
            if values[key] == module[key]:
                values[key] = None
        return cls(**values)


def _settings_fields(settings):
    return {f.name: getattr(settings, f.name) for f in dataclasses.fields(settings)}


def _settings_dict(settings, terrain=None):
    if terrain is not None and not isinstance(terrain, str):
        raise TypeError(f"terrain must be a terrain spec such as \"rough:0.02:0.25:7\", not {terrain!r}")
    if settings is None:
        return None if terrain is None else dict(terrain=terrain)
    if not isinstance(settings, Settings):
        raise TypeError(f"settings must be a hormodular.Settings, not {settings!r}")
    fields = _settings_fields(settings)
    if terrain is not None:
        fields["terrain"] = terrain
    return fields


# ---- Reports.

class Role(str, enum.Enum):
    """What a module found it is (docs/spec.md §5)."""

    UNKNOWN = "unknown"
    HEAD = "head"
    SHOULDER = "shoulder"
    LIMB = "limb"
    LEG = "leg"

    def __str__(self):
        return self.value


@dataclass(frozen=True)
class ModuleStatus:
    """What one module knows at the end: its local ID, role, gait-table key, the communication
    step it got its parameters, and which gait it runs (``"table"``, ``"default"``, ``"none"``)."""

    index: int
    local_id: Optional[int]
    role: Role
    key: Optional[int]
    discovered_step: Optional[int]
    configuration_id: Optional[int] = None
    gait: Optional[str] = None
    parameters: Optional[tuple] = None

    @classmethod
    def _from(cls, d):
        names = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in d.items() if k in names}
        values["role"] = Role(values.get("role", "unknown"))
        if values.get("parameters") is not None:
            values["parameters"] = tuple(values["parameters"])
        return cls(**values)


def _known(cls, report, skip=()):
    names = {f.name for f in dataclasses.fields(cls)} - set(skip)
    return {k: v for k, v in report.items() if k in names}


@dataclass(frozen=True)
class SimulationReport:
    """A run's report: the numbers of ``hormodular simulate --json`` (all of them in ``report``),
    the modules, and, when sampled, the trajectory (``time`` (N,), ``centre`` (N, 3) in m,
    ``joint_angles`` (N, modules) in degrees) and, with ``trace=True``, every hormone delivered
    (``hormones``, a structured array of :data:`HORMONE_DTYPE`)."""

    robot: str
    controller: str
    distance_m: Optional[float]
    speed_cm_s: Optional[float]
    sim_time_s: float
    steps: int
    dt_s: float
    control_period_s: float
    modules: tuple = ()
    protocol: Optional[str] = None
    configuration: Optional[str] = None
    configuration_recognised: Optional[bool] = None
    discovery_steps: Optional[int] = None
    gait_model: Optional[str] = None
    terrain: str = "flat"
    climb_m: Optional[float] = None
    events: tuple = ()
    transport: Optional[dict] = None
    phase_locking: Optional[dict] = None
    wall_time_s: float = field(default=0.0, repr=False)
    cpu_time_s: float = field(default=0.0, repr=False)
    sim_seconds_per_cpu_second: float = field(default=0.0, repr=False)
    report: dict = field(default_factory=dict, repr=False)
    time: Optional[np.ndarray] = field(default=None, repr=False)
    centre: Optional[np.ndarray] = field(default=None, repr=False)
    joint_angles: Optional[np.ndarray] = field(default=None, repr=False)
    hormones: Optional[np.ndarray] = field(default=None, repr=False)

    @property
    def distance(self):
        return self.distance_m

    @property
    def speed(self):
        return self.speed_cm_s


@dataclass(frozen=True)
class DiscoveryReport:
    """The hormone protocol alone (``hormodular discover --json``): the configuration it found,
    how many steps discovery took, and every module's status (all numbers in ``report``)."""

    robot: str
    protocol: str
    configuration: Optional[str]
    discovery_steps: Optional[int]
    modules: tuple = ()
    configuration_name: Optional[str] = None
    max_payload_bytes: Optional[int] = None
    settled: bool = True
    transport: Optional[dict] = None
    report: dict = field(default_factory=dict, repr=False)


@dataclass(frozen=True)
class RenderReport:
    """What :func:`render` wrote: the file, its frames and the OpenGL that drew them."""

    out: str
    frames: int
    backend: str
    note: str = ""


# One row per hormone delivered (simulate(trace=True)): the CLI's --trace-hormones columns.
HORMONE_DTYPE = np.dtype([("step", "i8"), ("from_module", "i4"), ("from_connector", "U5"), ("to_module", "i4"),
                          ("to_connector", "U5"), ("type", "U10"), ("payload", "U64")])


# ---- Controllers of your own.

class ModuleProgram:
    """The program every module runs, written in Python: subclass it and pass the class to
    :func:`simulate` or :func:`discover` (``program=MyProgram``); one instance is made per module.
    Like the C++ ones it sees only its own ports, clock and sensors.

    - ``communicate(ports, clock, sensors)``: once per communication period. ``ports["front"].input``
      holds the hormones received since the last call (clear it when read), append to
      ``ports[c].output`` (or ``ports[c].send(payload, c)``) what to send.
    - ``joint_target(clock, sensors)``: every control period, the joint target in degrees.
    - ``status()``: what the module knows, for reports: a dict with any of ``local_id``, ``role``
      (``"head"``…), ``key``, ``configuration``, ``is_head``; None while it knows nothing. The
      reports' ``discovered_step`` is the communication step it has held its key from.

    What a call is handed (ports, their hormones, clock, sensors) is a copy: kept past the call it
    stays valid and unchanged.
    """

    def communicate(self, ports, clock, sensors):
        pass

    def joint_target(self, clock, sensors):
        return 0.0

    def status(self):
        return None


def read_ping_links(ports, orientation):
    """Per connector (front, right, back, left), what the pings received tell: None, or
    (remote connector, mating rotation, the neighbour's orientation) — the tree protocol's first step."""
    return _core.read_ping_links(ports, tuple(orientation))


def local_id_of(ports, orientation):
    """The module's local ID (docs/spec.md §3.3) from the pings on its ports."""
    return _core.local_id_of_ports(ports, tuple(orientation))


# ---- Runs.

def _float_array(values, name):
    """`values` as an array of floats, or our TypeError naming `name` (never numpy's "could not
    convert string to float")."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be numbers (an array or a list of them), not {values!r}") from None
    return array


def _genotype_text(genotype):
    """A genotype file's text from an array of 3 × modules + 1 genes."""
    genes = _float_array(genotype, "genotype")
    if genes.ndim != 1:
        raise ValueError(f"genotype: expected one row of 3 × modules + 1 genes, got an array of shape {genes.shape} "
                         "(for a batch use evaluate())")
    if genes.size < 1 or (genes.size - 1) % 3:
        raise Error(f"genotype: expected 3 × modules + 1 genes (A O Phi per module, then f), got {genes.size}")
    rows = [" ".join(repr(float(g)) for g in genes[i:i + 3]) for i in range(0, genes.size - 1, 3)]
    return "\n".join(rows + [repr(float(genes[-1]))]) + "\n"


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


def simulate(robot, genotype=None, *, controller=None, program=None, gaits=None, time=30.0, sample_period=0.01,
             settings=None, comm_period=0.1, control_period=None, protocol=None, gait_model=None, default_gait=True,
             imu_noise=0.0, seed=1, frequency=None, loss=0.0, duplicate=0.0, latency_ms=0.0, drift_ppm=0.0,
             random_phase=False, threads=False, scenario=None, trace=False, terrain=None, emulate_modules=False):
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
    ``protocol`` ("thesis", "tree"), ``gait_model`` ("sinusoid", "cpg"), ``imu_noise`` (degrees),
    ``seed``, ``frequency`` (Hz, for genotype files without one), the concurrent transport
    (``loss``, ``duplicate``, ``latency_ms``, ``drift_ppm``, ``random_phase``), ``threads``,
    ``scenario`` (a file), ``terrain`` (a spec: "slope:10", "rough:0.02:0.25:7", …;
    docs/terrain.md). ``sample_period=None`` skips the trajectory; ``trace=True`` keeps every
    hormone delivered. Ctrl-C stops it within a second (KeyboardInterrupt).
    """
    robot = _robot(robot)
    options = _run_options(robot, genotype, controller, program, settings, terrain, dict(
        gaits=gaits, time=time, sample_period=sample_period, comm_period=comm_period, control_period=control_period,
        protocol=protocol, gait_model=gait_model, default_gait=default_gait, imu_noise=imu_noise, seed=seed,
        frequency=frequency, loss=loss, duplicate=duplicate, latency_ms=latency_ms, drift_ppm=drift_ppm,
        random_phase=random_phase, threads=threads, scenario=scenario, trace=trace, emulate_modules=emulate_modules))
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


def discover(robot, *, protocol=None, gaits=None, program=None, loss=0.0, duplicate=0.0, latency_ms=0.0,
             drift_ppm=0.0, random_phase=False, seed=1, threads=False, emulate_modules=False):
    """Runs the hormone protocol alone, without physics (``hormodular discover``): what every
    module finds out. ``program``: your :class:`ModuleProgram` subclass instead of the protocol's,
    or ``"firmware"`` (the module firmware's C); ``emulate_modules=True`` also runs the firmware on
    one emulated ATmega2560 per module (``report.report["emulated"]``).
    The transport options are :func:`simulate`'s. Returns a :class:`DiscoveryReport`."""
    robot = _robot(robot)
    if not isinstance(program, (type(None), type, str)):
        raise TypeError(f"program must be a ModuleProgram class (made once per module) or \"firmware\", not {program!r}")
    if isinstance(gaits, os.PathLike):
        gaits = os.fspath(gaits)
    run = _core.discover(robot._handle, dict(protocol=protocol, gaits=gaits, program=program, loss=loss,
                                             duplicate=duplicate, latency_ms=latency_ms, drift_ppm=drift_ppm,
                                             random_phase=random_phase, seed=seed, threads=threads,
                                             emulate_modules=emulate_modules))
    _warn(run["notes"])
    report = run["report"]
    values = _known(DiscoveryReport, report, skip=("report", "modules"))
    values["modules"] = tuple(ModuleStatus._from(m) for m in report.get("modules", []))
    return DiscoveryReport(report=report, **values)


def render(robot, out, genotype=None, *, controller=None, program=None, gaits=None, time=10.0, size=(640, 480),
           fps=30.0, strip=0, shadows=False, camera_distance=0.6, settings=None, comm_period=0.1,
           control_period=None, protocol=None, gait_model=None, default_gait=True, imu_noise=0.0, seed=1,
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


# ---- Stepping a simulation yourself.

@dataclass(frozen=True)
class SimulationState:
    """A moment of a :class:`Simulation`, by module index: joint angles (degrees), velocities
    (deg/s) and torques (N·m), module poses ``(n, 7)`` (x y z in m, quaternion w x y z), the IMU's
    gravity direction ``(n, 3)`` and angular rate ``(n, 3)`` (deg/s) in each module's frame, the
    robot's centre of mass (m) and its horizontal distance from the start (m)."""

    time: float
    joint_angles: np.ndarray = field(repr=False)
    joint_velocities: np.ndarray = field(repr=False)
    joint_torques: np.ndarray = field(repr=False)
    module_poses: np.ndarray = field(repr=False)
    gravity: np.ndarray = field(repr=False)
    angular_rate: np.ndarray = field(repr=False)
    centre: tuple = ()
    distance: float = 0.0


class Simulation:
    """A MuJoCo simulation of a robot you drive yourself, one physics step at a time.

    >>> sim = Simulation(snake(3))
    >>> sim.set_targets([30, 0, -30])
    >>> sim.step(100)
    >>> sim.state.joint_angles  # doctest: +SKIP
    """

    def __init__(self, robot, settings=None, terrain=None):
        self.robot = _robot(robot)
        self.settings = settings if settings is not None else Settings()
        self.terrain = terrain
        self._stepper = _core.Stepper(self.robot._handle, _settings_dict(self.settings, terrain))

    @property
    def modules(self):
        return self._stepper.modules

    @property
    def dt(self):
        """The physics timestep, s: what one step() advances."""
        return self._stepper.dt

    @property
    def time(self):
        return self._stepper.time

    @property
    def targets(self):
        """The joint targets now, degrees (a copy)."""
        return self._stepper.targets

    def set_targets(self, degrees):
        """The joint targets, degrees in [-90, 90], one per module index; held until set again."""
        self._stepper.set_targets(degrees)

    def step(self, n=1):
        """Advances ``n`` physics steps (each ``dt`` s) with the current targets."""
        self._stepper.step(n)

    def reset(self):
        """Back to the start: the robot at rest where it began, targets 0, time 0."""
        self._stepper.reset()

    @property
    def state(self):
        """The :class:`SimulationState` now (fresh arrays)."""
        return SimulationState(**self._stepper.state())

    def render(self, width=640, height=480):
        """The robot now, drawn offscreen: an (height, width, 3) uint8 array."""
        return self._stepper.render(width, height)

    def __repr__(self):
        return f"Simulation({self.robot!r}, time={self.time:g} s)"


# ---- Batches, bounds, genotypes, evolution.

def evaluate(robot, genotypes, eval_time=30.0, workers=1, settings=None, terrain=None):
    """Speeds in cm/s of a batch of open-loop genotypes (an N × D array, D = 3 × modules + 1),
    simulated on ``workers`` C++ threads with the GIL released; the same numbers for any number
    of workers. The robot's compiled model is kept for the next call with the same settings.
    Ctrl-C stops it between evaluations (KeyboardInterrupt)."""
    robot = _robot(robot)
    batch = _float_array(genotypes, "genotypes")
    if batch.ndim == 1:
        batch = batch[np.newaxis, :]
    if batch.ndim != 2:
        raise ValueError(f"genotypes: expected an N × D array (D = 3 × modules + 1), got shape {batch.shape}")
    if not _is_number(eval_time):
        raise TypeError(f"eval_time must be a number, not {eval_time!r}")
    eval_time = _as_whole(eval_time) if _is_whole(eval_time) else eval_time
    return _core.evaluate(robot._handle, batch, float(eval_time), workers, _settings_dict(settings, terrain))


def default_bounds(robot):
    """The genes' default ranges (what ``evolve`` searches): ``(lower, upper)``, each of
    3 × modules + 1 values (A O Φ per module, then f)."""
    return _core.default_bounds(_robot(robot)._handle)


def save_genotype(path, genotype, force=False):
    """Writes a genotype file (3 × modules + 1 genes: one "A O Phi" line per module, then f) that
    ``simulate(robot, path)`` and ``hormodular simulate --open-loop --params`` read. An existing
    file is replaced only with ``force=True``."""
    if not isinstance(force, bool):
        raise TypeError(f"force must be True or False, not {force!r}")
    _core.save_genotype(_path(path, "path"), _float_array(genotype, "genotype"), force)


def evolve(robot=None, out=None, *, resume=None, algorithm="de", population=40, generations=16, eval_time=30.0,
           seed=1, workers=1, protocol="tree", bounds=None, force=False, progress=None, gait_model="sinusoid",
           loss=0.0, duplicate=0.0, latency_ms=0.0, drift_ppm=0.0, random_phase=False, settings=None, terrain=None,
           aggregate="mean", terrain_seeds=None):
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
    each rough one. Returns a dict: ``folder``, ``best_speed_cm_s``, ``generations``,
    ``evaluations``, ``best_genotype`` (a genotype file's text), ``log`` and ``files`` (what the
    folder holds). The CLI's pictures are not drawn: ``hormodular plot DIR -o DIR`` draws fitness.png,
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
                   settings=settings, terrain=terrain, aggregate=aggregate, terrain_seeds=terrain_seeds)
    defaults = inspect.signature(evolve).parameters
    changed = [name for name, value in options.items() if value is not defaults[name].default
               and (type(value) is not type(defaults[name].default) or value != defaults[name].default)]
    options.update(robot=robot_file, out=None if out is None else _path(out, "out"),
                   resume=None if resume is None else _path(resume, "resume"), workers=workers,
                   settings=_settings_dict(settings), terrains=_terrain_list(terrain))
    del options["terrain"]
    return _core.evolve(options, changed, progress)


def _terrain_list(terrain):
    if terrain is None:
        return []
    terrains = [terrain] if isinstance(terrain, str) else list(terrain) if isinstance(terrain, (list, tuple)) else None
    if terrains is None or not all(isinstance(t, str) for t in terrains):
        raise TypeError(f"terrain must be a terrain spec or a list of them, not {terrain!r}")
    return terrains


# ---- Studies.

@dataclass(frozen=True)
class StudyTables:
    """The tables of a study's database (``hormodular study``, docs/studies.md), each a numpy
    structured array with the database's columns: ``cells``, ``runs``, ``generations``
    (one row per generation of every run) and ``best_genotypes``; ``name`` and ``definition`` (the
    study as JSON text) are the study's own row."""

    name: str
    definition: str
    cells: np.ndarray
    runs: np.ndarray
    generations: np.ndarray
    best_genotypes: np.ndarray


_SQL_DTYPES = {"INTEGER": np.int64, "REAL": np.float64, "TEXT": object}


def _table(connection, table):
    columns = connection.execute(f"PRAGMA table_info({table})").fetchall()
    dtype = [(name, _SQL_DTYPES[kind.upper()]) for _, name, kind, *_ in columns]
    rows = connection.execute(f"SELECT * FROM {table} ORDER BY rowid").fetchall()
    # NULL (a speed not known yet) is NaN in a float column.
    rows = [tuple(np.nan if value is None and dtype[i][1] is np.float64 else value for i, value in enumerate(row))
            for row in rows]
    return np.array(rows, dtype=dtype)


def load_study(folder):
    """The tables of the study in ``folder`` (its study.sqlite) as :class:`StudyTables`. Read only:
    the study may be running. Raises :class:`Error` for a folder without a study, a file that is not
    a study database or one written by a newer hormodular."""
    import sqlite3
    file = os.path.join(_path(folder, "folder"), "study.sqlite")
    if not os.path.isfile(file):
        raise Error(f"{folder}: holds no study (no study.sqlite)")
    try:
        connection = sqlite3.connect(f"file:{file}?mode=ro", uri=True)
        try:
            version = connection.execute("PRAGMA user_version").fetchone()[0]
            if version > _core.study_schema_version:
                raise Error(f"{file}: made by a newer hormodular (study schema {version}; this build reads schema "
                            f"{_core.study_schema_version} and older)")
            study = connection.execute("SELECT name, definition FROM study").fetchone()
            if version < 1 or study is None:
                raise Error(f"{file}: not a hormodular study database")
            return StudyTables(study[0], study[1], *(_table(connection, t) for t in
                                                     ("cells", "runs", "generations", "best_genotypes")))
        finally:
            connection.close()
    except sqlite3.DatabaseError as e:
        raise Error(f"{file}: not a hormodular study database ({e})") from None
