# SPDX-License-Identifier: GPL-3.0-or-later
# Type stub of the hormodular package, for editors and type checkers (docs/python.md is the guide).
import enum
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, Iterable, Optional, Sequence, SupportsIndex, Union

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    import pandas

__version__: str
PathLike = Union[str, os.PathLike]
ArrayLike = npt.ArrayLike

class Error(ValueError): ...

class Connector(enum.Enum):
    FRONT: int
    RIGHT: int
    BACK: int
    LEFT: int

ConnectorLike = Union[Connector, str]

@dataclass(frozen=True)
class Connection:
    module: int
    connector: str
    other: int
    other_connector: str
    rotation: int

@dataclass(frozen=True)
class Module:
    index: int
    local_id: int
    orientation: tuple[int, int, int]
    connections: tuple[Connection, ...]

class Robot:
    @classmethod
    def from_file(cls, path: PathLike) -> Robot: ...
    @classmethod
    def from_xml(cls, text: str, base_dir: PathLike = ".") -> Robot: ...
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> Optional[str]: ...
    @property
    def modules(self) -> tuple[Module, ...]: ...
    @property
    def connections(self) -> tuple[Connection, ...]: ...
    @property
    def local_ids(self) -> list[int]: ...
    @property
    def signature(self) -> int: ...
    @property
    def operation(self) -> Optional[str]: ...
    def mutate(self, seed: SupportsIndex = 1, *, limits: tuple[SupportsIndex, SupportsIndex] = (2, 12),
               max_depth: SupportsIndex = 12, operators: Union[None, str, Sequence[str]] = None,
               name: Optional[str] = None) -> Robot: ...
    def to_xml(self) -> str: ...
    def to_mjcf(self, settings: Optional[Settings] = None, terrain: Optional[str] = None) -> str: ...
    def __len__(self) -> int: ...
    def __hash__(self) -> int: ...

RobotLike = Union[Robot, PathLike]

def load_robot(path: PathLike) -> Robot: ...

class RobotBuilder:
    def __init__(self, name: str = "robot") -> None: ...
    def add_module(self, orientation: Optional[tuple[int, int, int]] = None) -> int: ...
    def connect(self, module: SupportsIndex, connector: ConnectorLike, other: SupportsIndex,
                other_connector: ConnectorLike, rotation: SupportsIndex = 0) -> RobotBuilder: ...
    def build(self) -> Robot: ...

def snake(n: SupportsIndex) -> Robot: ...
def random_tree(n: SupportsIndex, seed: SupportsIndex = 1) -> Robot: ...
def random_body(seed: SupportsIndex = 1, *, limits: tuple[SupportsIndex, SupportsIndex] = (2, 12),
                max_depth: SupportsIndex = 12, name: Optional[str] = None) -> Robot: ...
def crossover(a: RobotLike, b: RobotLike, seed: SupportsIndex = 1, *,
              limits: tuple[SupportsIndex, SupportsIndex] = (2, 12), max_depth: SupportsIndex = 12,
              name: Optional[str] = None) -> Robot: ...
def genotype_dimension(robot: RobotLike) -> int: ...

@dataclass(frozen=True)
class Settings:
    module: str = "thesis"
    timestep_s: float = 0.005
    friction: float = 1.0
    torque_limit_nm: Optional[float] = None
    speed_limit_rad_s: Optional[float] = None
    position_gain: float = 20.0
    velocity_gain: float = 0.2
    armature_kg_m2: float = 0.002
    contact_time_constant_s: float = 0.02
    contact_damping_ratio: float = 1.0
    solver_iterations: int = 50
    contact_pairs: str = "auto"
    servo_loop: str = "implicit"
    @classmethod
    def preset(cls, name: str) -> Settings: ...

class Role(str, enum.Enum):
    UNKNOWN = "unknown"
    HEAD = "head"
    SHOULDER = "shoulder"
    LIMB = "limb"
    LEG = "leg"

@dataclass(frozen=True)
class ModuleStatus:
    index: int
    local_id: Optional[int]
    role: Role
    key: Optional[int]
    discovered_step: Optional[int]
    configuration_id: Optional[int] = None
    gait: Optional[str] = None
    parameters: Optional[tuple[float, ...]] = None
    rule_place: Optional[dict] = None

@dataclass(frozen=True)
class SimulationReport:
    robot: str
    controller: str
    distance_m: Optional[float]
    speed_cm_s: Optional[float]
    sim_time_s: float
    steps: int
    dt_s: float
    control_period_s: float
    modules: tuple[ModuleStatus, ...] = ()
    protocol: Optional[str] = None
    configuration: Optional[str] = None
    configuration_recognised: Optional[bool] = None
    discovery_steps: Optional[int] = None
    gait_model: Optional[str] = None
    terrain: str = "flat"
    climb_m: Optional[float] = None
    events: tuple[dict, ...] = ()
    transport: Optional[dict] = None
    phase_locking: Optional[dict] = None
    fitness: Optional[dict] = None
    waypoints: Optional[dict] = None
    heading_deg: Optional[float] = None
    yaw_rate_deg_s: Optional[float] = None
    energy_j: Optional[float] = None
    cost_of_transport: Optional[float] = None
    displacement_m: Optional[tuple] = None
    wall_time_s: float = 0.0
    cpu_time_s: float = 0.0
    sim_seconds_per_cpu_second: float = 0.0
    report: dict = ...
    time: Optional[np.ndarray] = None
    centre: Optional[np.ndarray] = None
    joint_angles: Optional[np.ndarray] = None
    hormones: Optional[np.ndarray] = None
    @property
    def distance(self) -> Optional[float]: ...
    @property
    def speed(self) -> Optional[float]: ...

@dataclass(frozen=True)
class DiscoveryReport:
    robot: str
    protocol: str
    configuration: Optional[str]
    discovery_steps: Optional[int]
    modules: tuple[ModuleStatus, ...] = ()
    configuration_name: Optional[str] = None
    max_payload_bytes: Optional[int] = None
    settled: bool = True
    transport: Optional[dict] = None
    report: dict = ...

@dataclass(frozen=True)
class RenderReport:
    out: str
    frames: int
    backend: str
    note: str = ""

HORMONE_DTYPE: np.dtype

class Tick:
    step: int
    time: float
    dt: float

class Sensors:
    joint_angles: np.ndarray
    joint_velocities: np.ndarray
    gravity: np.ndarray
    angular_rate: np.ndarray

class ModuleClock:
    step: int
    time: float
    dt: float
    start_phase: Optional[float]

class ModuleSensors:
    joint_angle: float
    joint_velocity: float
    orientation: tuple[int, int, int]
    orientation_trusted: bool
    imu_live: bool
    gravity: list[float]
    angular_rate: list[float]

class PingHormone:
    sender_orientation: tuple[int, int, int]
    def __init__(self, sender_orientation: tuple[int, int, int] = (0, 0, 0)) -> None: ...

class LegHormone:
    def __init__(self) -> None: ...

class HeadHormone:
    configuration_id: int
    discriminator: int
    def __init__(self, configuration_id: int = 0, discriminator: int = 0) -> None: ...

class SubtreeHormone:
    hash: int
    height: int
    def __init__(self, hash: int = 0, height: int = 0) -> None: ...

class TreeHeadHormone:
    signature: int
    sender_key: int
    default_phase: int
    def __init__(self, signature: int = 0, sender_key: int = 0, default_phase: int = 0) -> None: ...

class PhaseHormone:
    phase: int
    def __init__(self, phase: int = 0) -> None: ...

class CustomHormone:
    type: int
    data: bytes
    def __init__(self, type: int, data: bytes = b"") -> None: ...

Payload = Union[PingHormone, LegHormone, HeadHormone, SubtreeHormone, TreeHeadHormone, PhaseHormone, CustomHormone]

class Hormone:
    source: Connector
    payload: Payload
    arrived_at: float
    type: str
    def __init__(self, source: ConnectorLike, payload: Payload) -> None: ...

class HormoneList(list[Hormone]): ...

class Port:
    input: HormoneList
    output: HormoneList
    def send(self, payload: Payload, source: ConnectorLike) -> None: ...

class Ports:
    def __getitem__(self, connector: ConnectorLike, /) -> Port: ...
    def __len__(self) -> int: ...

class ModuleProgram:
    def communicate(self, ports: Ports, clock: ModuleClock, sensors: ModuleSensors) -> None: ...
    def joint_target(self, clock: ModuleClock, sensors: ModuleSensors) -> float: ...
    def status(self) -> Optional[dict]: ...

def read_ping_links(ports: Ports, orientation: Sequence[int]) -> list[Optional[tuple[Connector, int, tuple[int, int, int]]]]: ...
def local_id_of(ports: Ports, orientation: Sequence[int]) -> int: ...

Controller = Callable[[Tick, Sensors], ArrayLike]
Genotype = Union[ArrayLike, PathLike]

def simulate(robot: RobotLike, genotype: Optional[Genotype] = None, *, controller: Optional[Controller] = None,
             program: Union[None, type[ModuleProgram], str] = None, gaits: Union[None, PathLike, Iterable[PathLike]] = None,
             time: float = 30.0, sample_period: Optional[float] = 0.01, settings: Optional[Settings] = None,
             comm_period: float = 0.1, control_period: Optional[float] = None, protocol: Optional[str] = None,
             gait_model: Optional[str] = None, default_gait: bool = True, imu_noise: float = 0.0, seed: int = 1,
             frequency: Optional[float] = None, loss: float = 0.0, duplicate: float = 0.0, latency_ms: float = 0.0,
             drift_ppm: float = 0.0, random_phase: bool = False, threads: bool = False,
             scenario: Optional[PathLike] = None, trace: bool = False,
             terrain: Optional[str] = None, emulate_modules: bool = False,
             fitness: Optional[str] = None, waypoints: Union[None, PathLike, Sequence[tuple[float, float]]] = None,
             waypoint_radius: float = 0.15) -> SimulationReport: ...

def discover(robot: RobotLike, *, protocol: Optional[str] = None, gaits: Optional[PathLike] = None,
             gait_model: Optional[str] = None, program: Union[None, type[ModuleProgram], str] = None, loss: float = 0.0, duplicate: float = 0.0,
             latency_ms: float = 0.0, drift_ppm: float = 0.0, random_phase: bool = False, seed: int = 1,
             threads: bool = False, emulate_modules: bool = False) -> DiscoveryReport: ...

def render(robot: RobotLike, out: PathLike, genotype: Optional[Genotype] = None, *,
           controller: Optional[Controller] = None, program: Union[None, type[ModuleProgram], str] = None,
           gaits: Union[None, PathLike, Iterable[PathLike]] = None, time: float = 10.0,
           size: tuple[int, int] = (640, 480), fps: float = 30.0, strip: int = 0, shadows: bool = False,
           camera_distance: float = 0.6, settings: Optional[Settings] = None, comm_period: float = 0.1,
           control_period: Optional[float] = None, protocol: Optional[str] = None, gait_model: Optional[str] = None,
           default_gait: bool = True, imu_noise: float = 0.0, seed: int = 1, frequency: Optional[float] = None,
           scenario: Optional[PathLike] = None, terrain: Optional[str] = None) -> RenderReport: ...

@dataclass(frozen=True)
class SimulationState:
    time: float
    joint_angles: np.ndarray
    joint_velocities: np.ndarray
    joint_torques: np.ndarray
    module_poses: np.ndarray
    gravity: np.ndarray
    angular_rate: np.ndarray
    centre: tuple[float, float, float] = ...
    distance: float = 0.0
    energy_j: float = 0.0
    mass_kg: float = 0.0
    turned_deg: float = 0.0

class Simulation:
    robot: Robot
    settings: Settings
    terrain: Optional[str]
    def __init__(self, robot: RobotLike, settings: Optional[Settings] = None, terrain: Optional[str] = None) -> None: ...
    @property
    def modules(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def targets(self) -> np.ndarray: ...
    def set_targets(self, degrees: ArrayLike) -> None: ...
    def step(self, n: SupportsIndex = 1) -> None: ...
    def reset(self) -> None: ...
    @property
    def state(self) -> SimulationState: ...
    def render(self, width: SupportsIndex = 640, height: SupportsIndex = 480) -> np.ndarray: ...

def evaluate(robot: Optional[RobotLike] = None, genotypes: Optional[ArrayLike] = None, eval_time: float = 30.0,
             workers: int = 1, settings: Optional[Settings] = None, terrain: Optional[str] = None, *,
             pairs: Optional[Sequence[tuple[RobotLike, ArrayLike]]] = None, gait_model: str = "sinusoid",
             protocol: str = "tree") -> np.ndarray: ...
def default_bounds(robot: RobotLike) -> tuple[np.ndarray, np.ndarray]: ...
def save_genotype(path: PathLike, genotype: ArrayLike, force: bool = False) -> None: ...
def load_genotype(path: PathLike, gait_model: str = "sinusoid") -> np.ndarray: ...
def evolve(robot: Optional[RobotLike] = None, out: Optional[PathLike] = None, *, resume: Optional[PathLike] = None,
           algorithm: Optional[str] = None, population: int = 40, generations: int = 16, eval_time: float = 30.0,
           seed: int = 1, workers: int = 1, protocol: str = "tree", bounds: Optional[str] = None, force: bool = False,
           progress: Optional[Callable[[dict], None]] = None, gait_model: str = "sinusoid", loss: float = 0.0,
           duplicate: float = 0.0, latency_ms: float = 0.0, drift_ppm: float = 0.0, random_phase: bool = False,
           settings: Optional[Settings] = None, terrain: Union[None, str, Iterable[str]] = None,
           aggregate: str = "mean", terrain_seeds: Optional[int] = None, fitness: str = "speed",
           objectives: Union[None, str, Sequence[str]] = None) -> dict: ...

@dataclass(frozen=True)
class StudyTables:
    name: str
    definition: str
    cells: np.ndarray
    runs: np.ndarray
    generations: np.ndarray
    best_genotypes: np.ndarray
    def to_pandas(self) -> dict[str, pandas.DataFrame]: ...

def load_study(folder: PathLike) -> StudyTables: ...
def study(file: PathLike, out: PathLike, resume: bool = False, *, workers: Optional[int] = None,
          progress: Optional[Callable[[dict], None]] = None) -> StudyTables: ...

@dataclass(frozen=True)
class BodyTables:
    folder: str
    run: dict
    bodies: np.ndarray
    batches: np.ndarray
    archive: np.ndarray
    def robot_file(self, body: int) -> str: ...
    def gait_folder(self, body: int) -> str: ...
    def best(self) -> Optional[int]: ...
    def to_pandas(self) -> dict[str, pandas.DataFrame]: ...

def load_bodies(folder: PathLike) -> BodyTables: ...
def evolve_body(out: Optional[PathLike] = None, *, resume: Optional[PathLike] = None, workers: Optional[int] = None,
                progress: Optional[Callable[[dict], None]] = None, algorithm: str = "generational",
                bodies: int = 100, population: int = 10, batch: int = 10, crossover: float = 0.2,
                modules: tuple[int, int] = (2, 12), max_depth: int = 12, seed: int = 1,
                start: Union[PathLike, Sequence[PathLike]] = (), descriptors: tuple[str, str] = ("modules", "limbs"),
                inner_algorithm: str = "de", inner_budget: int = 60, inner_population: int = 10,
                eval_time: float = 10.0, gait_model: str = "cpg", inheritance: str = "none",
                module: Optional[str] = None, fitness: str = "speed") -> BodyTables: ...

class Rule:
    def __init__(self, hidden: int, parameters: ArrayLike) -> None: ...
    @property
    def hidden(self) -> int: ...
    @property
    def parameters(self) -> np.ndarray: ...
    @property
    def frequency_hz(self) -> float: ...
    @classmethod
    def input_names(cls) -> list[str]: ...
    def evaluate(self, place: Union[None, dict, ArrayLike] = None, **fields: Any) -> dict[str, float]: ...
    def to_text(self, comment: str = "") -> str: ...
    def save(self, path: PathLike, comment: str = "") -> None: ...

@dataclass(frozen=True)
class RuleRun:
    folder: str
    run: dict
    best_rule: str
    best: Rule
    fitness_cm_s: float
    log: np.ndarray
    def to_pandas(self) -> pandas.DataFrame: ...

def load_rule(path: Optional[PathLike] = None) -> Rule: ...
def load_rule_run(folder: PathLike) -> RuleRun: ...
def evolve_rule(out: Optional[PathLike] = None, *, resume: Optional[PathLike] = None, workers: Optional[int] = None,
                progress: Optional[Callable[[dict], None]] = None, force: bool = False,
                bodies: Union[PathLike, Sequence[PathLike]] = (), random_bodies: Optional[str] = None,
                test_bodies: Union[PathLike, Sequence[PathLike]] = (), random_test_bodies: Optional[str] = None,
                hidden: int = 6, population: int = 16, generations: int = 40, seed: int = 1, eval_time: float = 10.0,
                sigma: float = 0.05, aggregate: str = "mean", start: Optional[PathLike] = None) -> RuleRun: ...

def gait_models() -> dict[str, str]: ...
def terrain_kinds() -> dict[str, tuple[str, str]]: ...
def fitness_measures() -> dict[str, tuple[str, str, str, bool]]: ...
def protocols() -> dict[str, str]: ...
def load_plugin(path: PathLike) -> None: ...
def loaded_plugins() -> list[str]: ...
