# SPDX-License-Identifier: GPL-3.0-or-later
"""Genotypes: their layout, the genes' default ranges, genotype files written and read."""
import numpy as np

from . import _core
from ._core import Error
from ._values import _float_array, _path, _warn
from .robots import _robot


def genotype_dimension(robot):
    """D = 3 × modules + 1: A, O, Φ per module index, then f (a genotype file's layout)."""
    return 3 * len(_robot(robot)) + 1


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


def load_genotype(path, gait_model="sinusoid"):
    """The genes of a genotype file (docs/spec.md §4.3; what :func:`save_genotype`, ``evolve`` and
    ``hormodular evolve`` write) as a numpy array: per module A O Φ and the gait model's own
    columns (``gait_model="cpg"``: A O Φ K), then f. Checked as ``hormodular simulate --params``
    checks it: a bad file raises :class:`Error` naming the file and the line; a module whose
    |O| + A exceeds the joint's range is a warning."""
    if not isinstance(gait_model, str):
        raise TypeError(f"gait_model must be a gait model's name (str), not {gait_model!r}")
    genes, notes = _core.load_genotype(_path(path, "path"), gait_model)
    _warn(notes, stacklevel=3)
    return genes


def _genes_of_text(text):
    """The genes of a genotype hormodular wrote (formatGenotype's text: comments, then one row per
    module, then f) in their order; its numbers are written to round-trip exactly."""
    return np.array([float(token) for line in text.splitlines()
                     if line.strip() and line.lstrip()[0] not in "#%" for token in line.split()], dtype=float)
