# SPDX-License-Identifier: GPL-3.0-or-later
"""Robots: loaded from a file or text, built in code, made (a snake, a random tree, a random body)
or varied (:meth:`Robot.mutate`, :func:`crossover`)."""
import os
from dataclasses import dataclass

from . import _core
from ._core import Connector, Error
from ._values import _path, _warn, _whole
from .settings import _settings_dict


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
    :func:`snake`, :func:`random_tree`, :func:`random_body`, :meth:`mutate` or :func:`crossover`; a
    run never reads its file again."""

    __slots__ = ("_handle", "_xml", "_path", "_modules", "_operation")

    def __init__(self, handle, path=None, operation=None):
        if not isinstance(handle, _core.RobotHandle):
            raise TypeError("use Robot.from_file(path), Robot.from_xml(text), RobotBuilder, snake() or random_tree()")
        self._handle = handle
        self._path = path
        self._operation = operation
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

    @property
    def operation(self):
        """How :meth:`mutate` or :func:`crossover` made this robot from its parent(s): "add",
        "remove", "turn", "move" or "crossover"; None for a robot made any other way. Not part of
        the robot: equal robots may have been made differently."""
        return self._operation

    def mutate(self, seed=1, *, limits=(2, 12), max_depth=12, operators=None, name=None):
        """A child of this robot by one mutation drawn from ``operators`` (None: "add", "remove",
        "turn" and "move"; or a list of them), within ``limits`` (min, max) modules and ``max_depth``
        connections from module 0, no two modules overlapping (docs/bodies.md). Its
        :attr:`operation` says which mutation made it. The same seed gives the same child; raises
        :class:`Error` when no draw gives a valid child (a one-module robot with limits (1, 1))."""
        handle, operation = _core.mutate_body(self._handle, seed, limits, max_depth, operators,
                                              _body_name(name, self.name))
        return Robot(handle, operation=operation)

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


def _robot(robot, name="robot"):
    if isinstance(robot, Robot):
        return robot
    if isinstance(robot, (str, os.PathLike)):
        return Robot.from_file(robot)
    raise TypeError(f"{name} must be a Robot or a robot file's path, not {robot!r}")


def _body_name(name, default):
    if name is None:
        return default
    if not isinstance(name, str) or not name:
        raise TypeError(f"name must be a non-empty string or None, not {name!r}")
    return name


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



def random_body(seed=1, *, limits=(2, 12), max_depth=12, name=None):
    """A random body of modules that could be bolted together: its module count drawn uniformly in
    ``limits`` (min, max), grown as :func:`random_tree` grows one but never more than ``max_depth``
    connections from module 0. The same ``seed`` gives the same robot everywhere; raises
    :class:`Error` when no body of the count drawn fits the depth."""
    return Robot(_core.random_body(seed, limits, max_depth, _body_name(name, "")))  # "": random-body-SEED


def crossover(a, b, seed=1, *, limits=(2, 12), max_depth=12, name=None):
    """A child of robots ``a`` and ``b``: ``a`` with one of its subtrees (never module 0) replaced
    by a subtree of ``b``, bolted where the replaced one was, within ``limits`` and ``max_depth``
    as :meth:`Robot.mutate` (docs/bodies.md). Raises :class:`Error` when no draw gives a valid child
    (a parent of one module has no subtree to give or take)."""
    a, b = _robot(a, "a"), _robot(b, "b")
    handle, operation = _core.crossover_bodies(a._handle, b._handle, seed, limits, max_depth, _body_name(name, a.name))
    return Robot(handle, operation=operation)
