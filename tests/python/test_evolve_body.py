# SPDX-License-Identifier: GPL-3.0-or-later
"""hormodular.evolve_body and load_bodies: body evolution from Python, the same run as the CLI's,
its database as numpy structured arrays; bad options refused in Python's words."""
import math
import os
import subprocess

import numpy as np
import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))
TINY = dict(bodies=6, population=3, batch=3, modules=(2, 4), inner_budget=10, inner_population=5, eval_time=1.0,
            seed=3)
CLI_TINY = ["--bodies", "6", "--population", "3", "--batch", "3", "--modules", "2:4", "--inner-budget", "10",
            "--inner-population", "5", "--eval-time", "1", "--seed", "3", "--no-plot"]


def results(tables):
    """What a run found, without its timings."""
    b = tables.bodies
    return [(int(i), op, xml, float(s) if ok else None, gait)
            for i, op, xml, s, ok, gait in zip(b["id"], b["operation"], b["robot_xml"], b["score"], b["ok"], b["gait"])]


def test_evolve_body_is_the_clis_run_and_its_best_walks_as_reported(tmp_path):
    records = []
    tables = hormodular.evolve_body(tmp_path / "py", workers=2, progress=records.append, **TINY)
    assert len(tables.bodies) == 6 and len(tables.batches) == 2
    assert [r["bodies_done"] for r in records] == [1, 2, 3, 4, 5, 6]
    assert tables.run["algorithm"] == "generational" and tables.run["modules"] == [2, 4]
    subprocess.run([BINARY, "evolve-body", "--out", str(tmp_path / "cli"), *CLI_TINY], check=True,
                   capture_output=True)
    assert results(hormodular.load_bodies(tmp_path / "cli")) == results(tables)
    best = tables.best()
    row = tables.bodies[tables.bodies["id"] == best][0]
    assert row["score"] == np.max(tables.bodies["score"])
    report = hormodular.simulate(tables.robot_file(best), time=1.0)
    assert math.isclose(report.speed_cm_s, row["score"], rel_tol=1e-9, abs_tol=1e-9)
    assert os.path.isfile(os.path.join(tables.gait_folder(best), "index.txt"))
    frames = tables.to_pandas()
    assert list(frames["bodies"]["id"]) == [1, 2, 3, 4, 5, 6]


def test_resume_takes_no_option_that_shapes_the_run(tmp_path):
    hormodular.evolve_body(tmp_path / "run", **TINY)
    with pytest.raises(hormodular.Error, match="bodies"):
        hormodular.evolve_body(resume=tmp_path / "run", bodies=9)
    again = hormodular.evolve_body(resume=tmp_path / "run")
    assert len(again.bodies) == 6
    with pytest.raises(TypeError, match="one of them"):
        hormodular.evolve_body(tmp_path / "x", resume=tmp_path / "run")
    with pytest.raises(TypeError, match="one of them"):
        hormodular.evolve_body()
    with pytest.raises(hormodular.Error, match="resume: not a body-evolution run folder") as caught:
        hormodular.evolve_body(resume=tmp_path / "nothing")
    assert "--resume" not in str(caught.value)  # Python's name, not the CLI's


@pytest.mark.parametrize("options, words", [
    (dict(modules=(3, 2)), "modules"), (dict(modules=(0, 3)), "modules"), (dict(modules=(1, 251)), "modules"),
    (dict(modules=(2, float("nan"))), "modules"), (dict(bodies=0), "bodies"), (dict(bodies=-1), "bodies"),
    (dict(bodies=1e300), "bodies"), (dict(bodies=float("nan")), "bodies"), (dict(eval_time=float("inf")), "eval_time"),
    (dict(eval_time=0), "eval_time"), (dict(crossover=-1), "crossover"), (dict(inner_budget=0), "inner_budget"),
    (dict(inner_budget=9), "inner_budget"), (dict(descriptors=("modules", "wings")), "wings"),
    (dict(descriptors=("modules",)), "descriptors"), (dict(algorithm="nope"), "algorithm"),
    (dict(inner_algorithm="nope"), "inner_algorithm"), (dict(inheritance="darwinian"), "inheritance"),
    (dict(gait_model="nope"), "gait_model"), (dict(start=["/nonexistent.xml"]), "nonexistent"),
    (dict(start=[os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")]), "multidof-7-tripod"),
    (dict(max_depth=0), "max_depth"), (dict(seed=-1), "seed"), (dict(modules=(12, 12), max_depth=1), "max_depth")])
def test_bad_options_are_refused_in_pythons_words_and_write_nothing(tmp_path, options, words):
    with pytest.raises(hormodular.Error, match=words) as caught:
        hormodular.evolve_body(tmp_path / "run", **{**TINY, **options})
    assert "--" not in str(caught.value).replace("--modules", "")  # Python's names, not the CLI's flags
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("options, words", [
    (dict(bodies="6"), "bodies"), (dict(modules=5), "modules"), (dict(modules=("2", "4")), "modules"),
    (dict(algorithm=1), "algorithm"), (dict(descriptors="modules"), "descriptors"), (dict(start=[1]), "start"),
    (dict(workers="2"), "workers"), (dict(workers=True), "workers"), (dict(progress=1), "progress"),
    (dict(module=3), "module")])
def test_wrong_types_are_type_errors_naming_the_argument(tmp_path, options, words):
    with pytest.raises(TypeError, match=words):
        hormodular.evolve_body(tmp_path / "run", **{**TINY, **options})


def test_load_bodies_refuses_a_folder_without_a_run(tmp_path):
    with pytest.raises(hormodular.Error, match="no body-evolution run"):
        hormodular.load_bodies(tmp_path)
