# SPDX-License-Identifier: GPL-3.0-or-later
"""What a name can choose — gait models, terrain kinds, fitness measures, protocols — as the CLI's
registries hold them (with the help ``--help`` prints), and plugins that add to them."""
import os

from . import _core
from ._core import Error
from ._values import _path


def gait_models():
    """The gait models ``gait_model=`` can name: a dict of name → one-line help."""
    return dict(_core.gait_models())


def terrain_kinds():
    """The terrain kinds ``terrain=`` can name: a dict of name → (form, help), e.g.
    ``"slope": ("slope:DEG[:AZIMUTH_DEG]", …)``."""
    return dict(_core.terrain_kinds())


def fitness_measures():
    """The fitness measures ``fitness=`` can name: a dict of name → (form, help, unit,
    lower_is_better)."""
    return dict(_core.fitness_measures())


def protocols():
    """The hormone protocols ``protocol=`` can name: a dict of name → one-line help."""
    return dict(_core.protocols())


def load_plugin(path):
    """Loads a plugin (a shared library built against Hormodular's headers, docs/architecture.md
    "Registries") and registers what it defines, as ``hormodular --plugin FILE`` does: its gait
    models, terrain kinds, fitness measures or protocols are then names every call takes. Loading
    the same file again does nothing. Raises :class:`Error` naming the file."""
    path = _path(path, "path")
    if not path:
        raise Error("path: the value is empty")
    _core.load_plugin(path)


def loaded_plugins():
    """The plugins loaded so far (their canonical paths), in order."""
    return list(_core.loaded_plugins())


def _with_registry_names(function):
    """Fills a docstring's {gait_models}, {protocols}, {terrain_kinds} and {fitness_measures} with
    the registries' names at import (``hormodular.gait_models()`` and the others list them later,
    a plugin's too)."""
    names = {"gait_models": gait_models(), "protocols": protocols(), "terrain_kinds": terrain_kinds(),
             "fitness_measures": fitness_measures()}
    doc = function.__doc__ or ""
    for key, entries in names.items():
        doc = doc.replace("{" + key + "}", ", ".join(f'"{name}"' for name in entries))
    function.__doc__ = doc
    return function


def _load_environment_plugins():
    if os.environ.get("HORMODULAR_PLUGINS"):
        try:
            _core.load_plugins_from_environment()
        except Error as e:
            raise Error(str(e)) from None
