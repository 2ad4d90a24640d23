# SPDX-License-Identifier: GPL-3.0-or-later
"""Studies (``hormodular study``, docs/studies.md): run one, read its database."""
import os
from dataclasses import dataclass

import numpy as np

from . import _core
from ._core import Error
from ._values import _path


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
