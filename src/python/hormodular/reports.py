# SPDX-License-Identifier: GPL-3.0-or-later
"""What a run reports: modules' status, simulation, discovery and render reports, the hormone trace."""
import dataclasses
import enum
from dataclasses import dataclass, field
from typing import Optional

import numpy as np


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
    step it got its parameters, which gait it runs (``"table"``, ``"default"``, ``"rule"``,
    ``"none"``) and, tree protocol, its place in the tree (``rule_place``: the module rule's inputs,
    a dict of root, children, subtree_height, rest_height, parent_connector, own_connector,
    rotation and orientation)."""

    index: int
    local_id: Optional[int]
    role: Role
    key: Optional[int]
    discovered_step: Optional[int]
    configuration_id: Optional[int] = None
    gait: Optional[str] = None
    parameters: Optional[tuple] = None
    rule_place: Optional[dict] = None

    @classmethod
    def _from(cls, d):
        names = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in d.items() if k in names}
        values["role"] = Role(values.get("role", "unknown"))
        if values.get("parameters") is not None:
            values["parameters"] = tuple(values["parameters"])
        return cls(**values)


@dataclass(frozen=True)
class SimulationReport:
    """A run's report: the numbers of ``hormodular simulate --json`` (all of them in ``report``;
    the task measures ``heading_deg``, ``yaw_rate_deg_s``, ``energy_j`` and ``cost_of_transport``
    whatever the fitness, docs/tasks.md),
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
    fitness: Optional[dict] = None
    waypoints: Optional[dict] = None
    heading_deg: Optional[float] = None
    yaw_rate_deg_s: Optional[float] = None
    energy_j: Optional[float] = None
    cost_of_transport: Optional[float] = None
    displacement_m: Optional[tuple] = None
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
