# SPDX-License-Identifier: GPL-3.0-or-later
"""hormodular.load_study: a study's database as numpy structured arrays."""
import csv
import json
import os
import sqlite3
import subprocess

import numpy as np
import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))


@pytest.fixture(scope="module")
def study_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    study = {"name": "py", "robots": [os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")], "seeds": [5, 6],
             "evolve": {"population": 5, "generations": 2, "eval_time": 1}}
    (folder / "s.json").write_text(json.dumps(study))
    run = subprocess.run([BINARY, "study", str(folder / "s.json"), "-o", str(folder / "out"), "--workers", "1"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return folder / "out"


def test_load_study_gives_every_table_with_the_databases_columns(study_folder):
    tables = hormodular.load_study(study_folder)
    assert tables.name == "py"
    assert json.loads(tables.definition)["seeds"] == [5, 6]
    assert tables.cells["name"].tolist() == ["multidof-7-tripod/sinusoid/flat"]
    assert tables.runs["seed"].tolist() == [5, 6]
    assert tables.runs["status"].tolist() == ["done", "done"]
    assert tables.runs.dtype["best_cm_s"] == np.float64 and tables.runs.dtype["seed"] == np.int64
    assert len(tables.generations) == 6 and len(tables.best_genotypes) == 2
    # The generations are the runs' own logs, number for number.
    for run in tables.runs:
        with open(os.path.join(study_folder, run["folder"], "log.csv")) as log:
            rows = list(csv.DictReader(log))
        mine = tables.generations[tables.generations["run_id"] == run["id"]]
        assert [float(r["best_cm_s"]) for r in rows] == mine["best_cm_s"].tolist()
        assert [float(r["median_cm_s"]) for r in rows] == mine["median_cm_s"].tolist()
        assert run["best_cm_s"] == max(mine["best_cm_s"])  # DE keeps its champion in the population


def test_load_study_refuses_what_is_not_a_study(tmp_path, study_folder):
    with pytest.raises(hormodular.Error, match="holds no study"):
        hormodular.load_study(tmp_path)
    (tmp_path / "study.sqlite").write_text("not a database, only text that is long enough to be read " * 4)
    with pytest.raises(hormodular.Error, match="not a hormodular study database"):
        hormodular.load_study(tmp_path)
    newer = tmp_path / "newer"
    newer.mkdir()
    connection = sqlite3.connect(newer / "study.sqlite")
    connection.execute("PRAGMA user_version = 99")
    connection.close()
    with pytest.raises(hormodular.Error, match="newer hormodular"):
        hormodular.load_study(newer)
    with pytest.raises(TypeError):
        hormodular.load_study(3)
