# SPDX-License-Identifier: GPL-3.0-or-later
"""A simulation you step yourself."""
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .robots import _robot
from .settings import Settings, _settings_dict


@dataclass(frozen=True)
class SimulationState:
    """A moment of a :class:`Simulation`, by module index: joint angles (degrees), velocities
    (deg/s) and torques (N·m), module poses ``(n, 7)`` (x y z in m, quaternion w x y z), the IMU's
    gravity direction ``(n, 3)`` and angular rate ``(n, 3)`` (deg/s) in each module's frame, the
    robot's centre of mass (m) and its horizontal distance from the start (m), and since the
    start the servos' mechanical work ``energy_j`` (the sum of |τ·ω|·dt over every step), the
    robot's mass (kg) and the root module's net turn about the vertical (degrees, counterclockwise)."""

    time: float
    joint_angles: np.ndarray = field(repr=False)
    joint_velocities: np.ndarray = field(repr=False)
    joint_torques: np.ndarray = field(repr=False)
    module_poses: np.ndarray = field(repr=False)
    gravity: np.ndarray = field(repr=False)
    angular_rate: np.ndarray = field(repr=False)
    centre: tuple = ()
    distance: float = 0.0
    energy_j: float = 0.0
    mass_kg: float = 0.0
    turned_deg: float = 0.0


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
