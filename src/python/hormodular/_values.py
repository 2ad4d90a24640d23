# SPDX-License-Identifier: GPL-3.0-or-later
"""Python values in, checked the way the CLI checks its flags: paths, whole numbers, numbers and
arrays of them; a wrong type is our TypeError naming the argument, never numpy's or pybind11's."""
import dataclasses
import operator
import os
import warnings

import numpy as np

from ._core import Error


def _warn(notes, stacklevel=3):
    for note in notes:
        warnings.warn(note, stacklevel=stacklevel)


def _path(value, name):
    if isinstance(value, (str, os.PathLike)):
        return os.fspath(value)
    raise TypeError(f"{name} must be a path (str or os.PathLike), not {value!r}")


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


def _as_float(value):
    """A number (see _is_number) as a float; ±∞ for a whole number too large for a double (the C++
    side's rule), so that its range check names it."""
    try:
        return float(value)
    except OverflowError:
        return float("inf") if value > 0 else float("-inf")


def _whole(value, name, low, high):
    whole = _as_whole(value)
    if whole is None:
        raise TypeError(f"{name} must be a whole number (int), not {value!r}")
    value = whole
    if not low <= value <= high:
        raise Error(f"{name}: {value} is out of range: expected a whole number in [{low}, {high}]")
    return int(value)


def _float_array(values, name):
    """`values` as an array of floats, or our TypeError naming `name` (never numpy's "could not
    convert string to float")."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be numbers (an array or a list of them), not {values!r}") from None
    return array


def _known(cls, report, skip=()):
    names = {f.name for f in dataclasses.fields(cls)} - set(skip)
    return {k: v for k, v in report.items() if k in names}
