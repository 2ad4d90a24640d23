# SPDX-License-Identifier: GPL-3.0-or-later
"""Studies (``hormodular study``, docs/studies.md): run one, read its database."""
import logging
import os
from dataclasses import dataclass
from urllib.parse import quote

import numpy as np

from . import _core
from ._core import Error
from ._values import _as_float, _is_bool, _is_number, _path
from .genotypes import _genes_of_text

_TABLES = ("cells", "runs", "generations", "best_genotypes")


@dataclass(frozen=True)
class StudyTables:
    """The tables of a study's database (``hormodular study``, docs/studies.md), each a numpy
    structured array with the database's columns: ``cells``, ``runs``, ``generations``
    (one row per generation of every run) and ``best_genotypes`` (each run's best genotype, its
    genes as an array: :func:`load_genotype`'s); ``name`` and ``definition`` (the study as JSON
    text) are the study's own row. :meth:`to_pandas` gives them as pandas DataFrames."""

    name: str
    definition: str
    cells: np.ndarray
    runs: np.ndarray
    generations: np.ndarray
    best_genotypes: np.ndarray

    def to_pandas(self):
        """The tables as pandas DataFrames, by name (``cells``, ``runs``, ``generations``,
        ``best_genotypes``), with the same columns. Needs pandas (Debian's python3-pandas), which
        ``import hormodular`` does not."""
        return _to_pandas(self, _TABLES, "StudyTables.to_pandas()")


def _to_pandas(tables, names, who):
    """The structured arrays `names` of `tables` as pandas DataFrames, by name (text columns as lists)."""
    try:
        import pandas
    except ImportError:
        raise ModuleNotFoundError(f"{who} needs pandas, which is not installed: install python3-pandas (apt-get "
                                  "install python3-pandas), or pandas with pip") from None
    return {name: pandas.DataFrame({column: list(table[column]) if table.dtype[column] == object else table[column]
                                    for column in table.dtype.names})
            for name, table in ((name, getattr(tables, name)) for name in names)}


_SQL_DTYPES = {"INTEGER": np.int64, "REAL": np.float64, "TEXT": object}


def _table(connection, table, null_integer=None):
    columns = connection.execute(f"PRAGMA table_info({table})").fetchall()
    dtype = [(name, _SQL_DTYPES[kind.upper()]) for _, name, kind, *_ in columns]
    rows = connection.execute(f"SELECT * FROM {table} ORDER BY rowid").fetchall()
    # NULL (a speed not known yet) is NaN in a float column; `null_integer` in an integer column.
    missing = {np.float64: np.nan, np.int64: null_integer, object: None}
    rows = [tuple(missing[dtype[i][1]] if value is None else value for i, value in enumerate(row)) for row in rows]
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
        connection = sqlite3.connect(f"file:{quote(os.path.abspath(file))}?mode=ro", uri=True)
        try:
            version = connection.execute("PRAGMA user_version").fetchone()[0]
            if version > _core.study_schema_version:
                raise Error(f"{file}: made by a newer hormodular (study schema {version}; this build reads schema "
                            f"{_core.study_schema_version} and older)")
            study = connection.execute("SELECT name, definition FROM study").fetchone()
            if version < 1 or study is None:
                raise Error(f"{file}: not a hormodular study database")
            tables = {t: _table(connection, t) for t in _TABLES}
        finally:
            connection.close()
    except sqlite3.DatabaseError as e:
        raise Error(f"{file}: not a hormodular study database ({e})") from None
    best = tables["best_genotypes"]
    genes = np.empty(len(best), dtype=object)  # filled one by one: a list of equal arrays would be a 2-D block
    for i, text in enumerate(best["genotype"]):
        genes[i] = _genes_of_text(text)
    best["genotype"] = genes
    return StudyTables(study[0], study[1], **tables)


def study(file, out, resume=False, *, workers=None, progress=None):
    """Runs the study of the study file ``file`` (docs/studies.md) into the study folder ``out``,
    as ``hormodular study FILE -o OUT`` does, and returns its :class:`StudyTables`. The same
    checks and refusals (a bad study file, a folder that holds other files or another study), the
    same folder, database and numbers. ``resume=True`` continues a stopped study (``--resume``):
    the runs done are kept, one in progress resumes from its checkpoint. ``workers``: evaluation
    threads (``--workers``; None: every core). ``progress(record)`` is called after every
    generation of every run with a dict: ``cell``, ``seed``, ``generation``, ``generations``,
    ``evaluations``, ``best_cm_s``, ``median_cm_s``, ``mean_cm_s``, ``worst_cm_s``, ``elapsed_s``
    (the run's), ``cells_done``, ``cells``, ``runs_done``, ``runs``, ``eta_s`` (None while not
    known), ``run_finished``, ``bodies_done`` and ``bodies`` (a body cell's run: its bodies
    evaluated and in all, after every body, its batches the generations; 0 for a robot's run). What
    the CLI notes ("resuming …") goes to the ``hormodular`` logger (INFO). Ctrl-C stops it once the evaluations running finish (KeyboardInterrupt), the
    folder ready for ``resume=True``."""
    file, out = _path(file, "file"), _path(out, "out")
    if not _is_bool(resume):
        raise TypeError(f"resume must be True or False, not {resume!r}")
    if workers is not None and not _is_number(workers):
        raise TypeError(f"workers must be a whole number (int), or None for every core, not {workers!r}")
    if progress is not None and not callable(progress):
        raise TypeError(f"progress must be a function of one record, not {progress!r}")
    _core.run_study(file, out, bool(resume), None if workers is None else _as_float(workers), progress,
                    logging.getLogger("hormodular").info)
    return load_study(out)
