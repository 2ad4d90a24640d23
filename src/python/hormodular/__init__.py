# SPDX-License-Identifier: GPL-3.0-or-later
"""Hormodular from Python: modular robots, their hormone controller, and your own controllers.

Build or load a robot (:class:`Robot`, :class:`RobotBuilder`, :func:`snake`, :func:`random_tree`),
vary bodies (:func:`random_body`, :meth:`Robot.mutate`, :func:`crossover`),
simulate it with the hormone controller, an open-loop genotype, a controller function of yours
or a module program of yours (:func:`simulate`), step a simulation yourself
(:class:`Simulation`), run the hormone protocol alone (:func:`discover`), render
(:func:`render`), evaluate batches of genotypes for your own optimiser (:func:`evaluate`),
evolve gaits (:func:`evolve`), bodies with their gaits (:func:`evolve_body`, :func:`load_bodies`),
one module rule over many bodies (:func:`evolve_rule`, :class:`Rule`, :func:`load_rule`)
and run studies of many (:func:`study`, :func:`load_study`). The
options and their ranges are the CLI's (``comm_period`` is ``--comm-period``); a wrong type
raises ``TypeError``, a bad value :class:`Error` (a ``ValueError``) with the CLI's message. The Python guide: docs/python.md.
"""
# The package's face: each concern is a module of its own (robots, settings, reports, programs,
# runs, simulation, genotypes, evolution, bodies, rules, studies, registries); __all__ is the public API, typed in __init__.pyi
# (tests/python/test_stub.py keeps the two the same).
from . import _core
from .registries import _load_environment_plugins

_load_environment_plugins()  # HORMODULAR_PLUGINS, as the CLI reads it, before the docstrings name the kinds
from ._core import (Connector, CustomHormone, Error, HeadHormone, Hormone, HormoneList, LegHormone, ModuleClock,
                    ModuleSensors, PhaseHormone, PingHormone, Port, Ports, Sensors, SubtreeHormone, Tick,
                    TreeHeadHormone)
from .bodies import BodyTables, evolve_body, load_bodies
from .evolution import evaluate, evolve
from .genotypes import default_bounds, genotype_dimension, load_genotype, save_genotype
from .programs import ModuleProgram, local_id_of, read_ping_links
from .registries import (fitness_measures, gait_models, load_plugin, loaded_plugins,
                         protocols, terrain_kinds)
from .reports import HORMONE_DTYPE, DiscoveryReport, ModuleStatus, RenderReport, Role, SimulationReport
from .rules import Rule, RuleRun, evolve_rule, load_rule, load_rule_run
from .robots import Connection, Module, Robot, RobotBuilder, crossover, load_robot, random_body, random_tree, snake
from .runs import discover, render, simulate
from .settings import Settings
from .simulation import Simulation, SimulationState
from .studies import StudyTables, load_study, study

__all__ = ["Error", "Robot", "RobotBuilder", "Module", "Connection", "snake", "random_tree", "random_body", "crossover",
           "load_robot", "Settings",
           "Role", "ModuleStatus", "SimulationReport", "DiscoveryReport", "RenderReport", "SimulationState",
           "Simulation", "ModuleProgram", "simulate", "discover", "render", "evaluate", "evolve", "default_bounds",
           "save_genotype", "genotype_dimension", "read_ping_links", "local_id_of", "Connector", "Hormone",
           "HormoneList", "Port", "Ports", "ModuleClock", "ModuleSensors", "Tick", "Sensors", "PingHormone",
           "LegHormone", "HeadHormone", "SubtreeHormone", "TreeHeadHormone", "PhaseHormone", "CustomHormone",
           "HORMONE_DTYPE", "StudyTables", "load_study", "study", "load_genotype", "gait_models", "terrain_kinds",
           "fitness_measures", "protocols", "load_plugin", "loaded_plugins", "BodyTables", "evolve_body",
           "load_bodies", "Rule", "RuleRun", "evolve_rule", "load_rule", "load_rule_run", "__version__"]
__version__ = _core.version

