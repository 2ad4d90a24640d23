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


def run_study(folder, study):
    """Writes `study` to folder/s.json and runs it with the CLI into folder/out."""
    (folder / "s.json").write_text(json.dumps(study))
    run = subprocess.run([BINARY, "study", str(folder / "s.json"), "-o", str(folder / "out"), "--workers", "1"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return folder / "out"


@pytest.fixture(scope="module")
def study_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    study = {"name": "py", "robots": [os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")], "seeds": [5, 6],
             "evolve": {"population": 5, "generations": 2, "eval_time": 1}}
    return run_study(folder, study)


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


# ---- The Mann-Whitney U test against scipy ---------------------------------------------------------
# The report's U, p-value and exact flag for two cells whose done runs have the given best speeds,
# against scipy.stats on both sides of the exact/normal cut-over (60 runs, src/study/statistics.cpp).



@pytest.fixture(scope="module")
def scipy_stats():
    try:
        import scipy.stats
    except ImportError:  # never a skip: ./run deps installs it
        pytest.fail("scipy is missing (./run deps installs python3-scipy): the U test's independent reference")
    return scipy.stats


@pytest.fixture(scope="module")
def two_cell_study(tmp_path_factory):
    """A real study of two cells of one robot, whose runs the tests replace with their own."""
    folder = tmp_path_factory.mktemp("two-cells")
    study = {"name": "u", "robots": [os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")],
             "gait_models": ["sinusoid", "cpg"], "seeds": [1],
             "evolve": {"population": 5, "generations": 1, "eval_time": 0.2}}
    return run_study(folder, study)


def report_comparison(study_folder, tmp_path, a, b):
    folder = tmp_path / "study"
    folder.mkdir()
    database = folder / "study.sqlite"
    source = sqlite3.connect(study_folder / "study.sqlite")
    copy = sqlite3.connect(database)
    source.backup(copy)
    source.close()
    copy.execute("DELETE FROM best_genotypes")
    copy.execute("DELETE FROM generations")
    copy.execute("DELETE FROM runs")
    for cell, speeds in ((1, a), (2, b)):
        for seed, speed in enumerate(speeds):
            copy.execute("INSERT INTO runs (cell_id, seed, folder, status, best_cm_s) VALUES (?, ?, ?, 'done', ?)",
                         (cell, seed, f"runs/x/{seed}", float(speed)))
    copy.commit()
    copy.close()
    report = subprocess.run([BINARY, "study", "report", str(folder), "--json"], capture_output=True, text=True)
    assert report.returncode == 0, report.stderr
    comparisons = json.loads(report.stdout)["comparisons"]
    assert len(comparisons) == 1
    return comparisons[0]


def exact_conditional_p(scipy_stats, a, b):
    """The exact two-sided p-value given the ties: every split of the pooled runs, enumerated by scipy."""
    def u_statistic(x, y, axis):
        return scipy_stats.mannwhitneyu(x, y, axis=axis, method="asymptotic").statistic
    result = scipy_stats.permutation_test((a, b), u_statistic, permutation_type="independent", vectorized=True,
                                          n_resamples=np.inf, alternative="two-sided")
    return result.pvalue


@pytest.mark.parametrize("sizes", [(6, 5), (30, 30), (31, 30), (40, 45)])
def test_u_test_without_ties_is_scipys_exact_up_to_60_runs_and_its_normal_approximation_above(
        two_cell_study, tmp_path, sizes, scipy_stats):
    rng = np.random.default_rng(sum(sizes))
    a = rng.normal(10, 2, sizes[0])
    b = rng.normal(11, 2, sizes[1])
    mine = report_comparison(two_cell_study, tmp_path, a, b)
    exact = sum(sizes) <= 60
    assert mine["exact"] == exact
    scipy = scipy_stats.mannwhitneyu(a, b, alternative="two-sided", method="exact" if exact else "asymptotic",
                                     use_continuity=True)
    assert mine["u"] == scipy.statistic
    assert mine["p_value"] == pytest.approx(scipy.pvalue, rel=1e-9)
    assert mine["a12"] == pytest.approx(scipy.statistic / (sizes[0] * sizes[1]), rel=1e-12)


@pytest.mark.parametrize("sizes", [(7, 8), (9, 6)])
def test_u_test_with_ties_up_to_60_runs_is_the_exact_conditional_test(two_cell_study, tmp_path, sizes, scipy_stats):
    rng = np.random.default_rng(7 * sizes[0] + sizes[1])
    a = np.round(rng.normal(10, 1, sizes[0]))  # whole cm/s: ties within and between the cells
    b = np.round(rng.normal(10.8, 1, sizes[1]))
    assert len(np.unique(np.concatenate([a, b]))) < sum(sizes)
    mine = report_comparison(two_cell_study, tmp_path, a, b)
    assert mine["exact"]
    assert mine["u"] == scipy_stats.mannwhitneyu(a, b).statistic
    assert mine["p_value"] == pytest.approx(exact_conditional_p(scipy_stats, a, b), rel=1e-9)


@pytest.mark.parametrize("sizes", [(31, 30), (50, 60)])
def test_u_test_with_ties_above_60_runs_is_scipys_tie_corrected_normal_approximation(two_cell_study, tmp_path, sizes,
                                                                                    scipy_stats):
    rng = np.random.default_rng(sizes[0] + 3 * sizes[1])
    a = np.round(rng.normal(10, 2, sizes[0]))
    b = np.round(rng.normal(11, 2, sizes[1]))
    assert len(np.unique(np.concatenate([a, b]))) < sum(sizes) / 3
    mine = report_comparison(two_cell_study, tmp_path, a, b)
    assert not mine["exact"]
    scipy = scipy_stats.mannwhitneyu(a, b, alternative="two-sided", method="asymptotic", use_continuity=True)
    assert mine["u"] == scipy.statistic
    assert mine["p_value"] == pytest.approx(scipy.pvalue, rel=1e-9)


def test_u_test_of_all_equal_runs_is_no_evidence_on_both_sides_of_the_cut_over(two_cell_study, tmp_path):
    for n in (30, 31):
        folder = tmp_path / str(n)
        folder.mkdir()
        mine = report_comparison(two_cell_study, folder, [5.0] * n, [5.0] * 30)
        assert mine["exact"] == (n + 30 <= 60)
        assert mine["p_value"] == 1.0 and mine["u"] == n * 30 / 2
