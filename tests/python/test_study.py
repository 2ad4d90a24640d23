# SPDX-License-Identifier: GPL-3.0-or-later
"""hormodular.study and load_study: a study run from Python, its database as numpy structured
arrays and pandas DataFrames; load_genotype."""
import csv
import json
import logging
import os
import sqlite3
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))


TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
SMALL_STUDY = {"name": "py", "robots": [TRIPOD], "seeds": [5, 6], "evolve": {"population": 5, "generations": 2,
                                                                             "eval_time": 1}}
TIMES = {"wall_s", "cpu_s", "elapsed_s"}  # what depends on the machine, not on the inputs


def run_study(folder, study):
    """Writes `study` to folder/s.json and runs it with the CLI into folder/out."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "s.json").write_text(json.dumps(study))
    run = subprocess.run([BINARY, "study", str(folder / "s.json"), "-o", str(folder / "out"), "--workers", "1"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return folder / "out"


@pytest.fixture(scope="module")
def study_folder(tmp_path_factory):
    return run_study(tmp_path_factory.mktemp("study"), SMALL_STUDY)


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


# ---- hormodular.study: the CLI's study from Python ---------------------------------------------------

def without_times(table):
    return [tuple(row[name] for name in table.dtype.names if name not in TIMES) for row in table]


def assert_same_study(mine, theirs):
    assert (mine.name, mine.definition) == (theirs.name, theirs.definition)
    for name in ("cells", "runs", "generations"):
        assert without_times(getattr(mine, name)) == without_times(getattr(theirs, name)), name
    assert mine.best_genotypes["run_id"].tolist() == theirs.best_genotypes["run_id"].tolist()
    for a, b in zip(mine.best_genotypes["genotype"], theirs.best_genotypes["genotype"]):
        assert np.array_equal(a, b)


def write_study(folder, study):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "s.json").write_text(json.dumps(study))
    return folder / "s.json"


def test_study_from_python_is_the_clis_study_number_for_number(tmp_path, study_folder):
    records = []
    tables = hormodular.study(write_study(tmp_path, SMALL_STUDY), tmp_path / "out", workers=1,
                              progress=records.append)
    assert_same_study(tables, hormodular.load_study(study_folder))
    assert_same_study(tables, hormodular.load_study(tmp_path / "out"))
    for run in tables.runs:  # the same run folders, file for file
        mine, cli = tmp_path / "out" / run["folder"], study_folder / run["folder"]
        assert sorted(os.listdir(mine)) == sorted(os.listdir(cli))
        assert (mine / "best.genotype").read_text() == (cli / "best.genotype").read_text()
    # Progress: every generation of every run (0 to 2), then its end; the last one says all is done.
    assert [(r["seed"], r["generation"], r["run_finished"]) for r in records] == [
        (5, 0, False), (5, 1, False), (5, 2, False), (5, 2, True),
        (6, 0, False), (6, 1, False), (6, 2, False), (6, 2, True)]
    assert records[-1]["runs_done"] == records[-1]["runs"] == 2 and records[-1]["cells_done"] == 1
    assert records[-1]["cell"] == "multidof-7-tripod/sinusoid/flat" and records[-1]["generations"] == 2
    assert [r["best_cm_s"] for r in records if r["seed"] == 6 and not r["run_finished"]] == \
        tables.generations[tables.generations["run_id"] == 2]["best_cm_s"].tolist()
    assert records[0]["eta_s"] is None


def test_best_genotypes_are_arrays_of_the_runs_best_genotype_files(study_folder):
    tables = hormodular.load_study(study_folder)
    assert tables.best_genotypes.dtype["genotype"] == object
    for run_id, genes in tables.best_genotypes:
        run = tables.runs[tables.runs["id"] == run_id][0]
        assert genes.dtype == np.float64 and genes.shape == (22,)
        assert np.array_equal(genes, hormodular.load_genotype(study_folder / run["folder"] / "best.genotype"))
        # and it walks at the speed the study recorded
        walked = hormodular.simulate(TRIPOD, genes, time=1, sample_period=None)
        assert walked.speed_cm_s == pytest.approx(run["best_cm_s"], rel=1e-12)


def test_study_resumes_and_refuses_what_the_cli_refuses(tmp_path, study_folder):
    file = write_study(tmp_path, SMALL_STUDY)
    out = tmp_path / "out"
    first = hormodular.study(file, out, workers=1)
    assert_same_study(hormodular.study(file, out, resume=True, workers=1), first)  # nothing left to run
    with pytest.raises(hormodular.Error, match="already holds a study: continue it with --resume"):
        hormodular.study(file, out, workers=1)
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(hormodular.Error, match=r"is not empty and holds no study \(notes.txt\)"):
        hormodular.study(file, other)
    assert os.listdir(other) == ["notes.txt"]  # left as it was
    with pytest.raises(hormodular.Error, match="no study folder to resume"):
        hormodular.study(file, tmp_path / "never", resume=True)
    changed = write_study(tmp_path / "changed", dict(SMALL_STUDY, seeds=[5, 7]))
    with pytest.raises(hormodular.Error, match='holds another study than .*"seeds" differs'):
        hormodular.study(changed, out, resume=True)
    with pytest.raises(hormodular.Error, match="missing.json: cannot open"):
        hormodular.study(tmp_path / "missing.json", tmp_path / "x")
    for key, value, message in (("evolve", {"population": 1.5}, "evolve.population"),
                                ("seeds", [], "seeds"), ("gait_models", ["square"], "square")):
        bad = write_study(tmp_path / key, dict(SMALL_STUDY, **{key: value}))
        with pytest.raises(hormodular.Error, match=message):
            hormodular.study(bad, tmp_path / key / "out")
        assert not (tmp_path / key / "out").exists()  # refused before anything is written
    with pytest.raises(hormodular.Error, match="out: the study folder is missing"):
        hormodular.study(file, "")


@pytest.mark.parametrize("workers", [float("nan"), 0, 0.5, 1025, np.float64("inf"), 10**400])
def test_study_refuses_a_bad_number_of_workers_as_the_cli_does(tmp_path, workers):
    with pytest.raises(hormodular.Error, match="^workers: "):
        hormodular.study(write_study(tmp_path, SMALL_STUDY), tmp_path / "out", workers=workers)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("arguments, name", [
    (dict(file=3), "file"), (dict(out=None), "out"), (dict(resume="yes"), "resume"), (dict(resume=1), "resume"),
    (dict(workers="2"), "workers"), (dict(workers=True), "workers"), (dict(workers=[1]), "workers"),
    (dict(progress=5), "progress")])
def test_study_refuses_a_wrong_type_naming_the_argument(tmp_path, arguments, name):
    call = dict(dict(file=write_study(tmp_path, SMALL_STUDY), out=tmp_path / "out"), **arguments)
    with pytest.raises(TypeError, match=f"^{name} must be"):
        hormodular.study(**call)
    assert not (tmp_path / "out").exists()


def test_an_error_in_progress_stops_the_study_and_it_resumes(tmp_path, study_folder, caplog):
    file = write_study(tmp_path, SMALL_STUDY)

    def fail_in_the_second_run(record):
        if record["seed"] == 6 and record["generation"] == 1:
            raise RuntimeError("mine")

    with pytest.raises(RuntimeError, match="mine"):
        hormodular.study(file, tmp_path / "out", workers=1, progress=fail_in_the_second_run)
    assert hormodular.load_study(tmp_path / "out").runs["status"].tolist() == ["done", "running"]
    with caplog.at_level(logging.INFO, logger="hormodular"):
        resumed = hormodular.study(file, tmp_path / "out", resume=True, workers=1)
    assert_same_study(resumed, hormodular.load_study(study_folder))
    # What the CLI notes on stderr, the hormodular logger says.
    assert [r.getMessage() for r in caplog.records if r.name == "hormodular"] == \
        ["resuming multidof-7-tripod/sinusoid/flat seed 6 at generation 1"]


def test_a_study_folder_of_any_name_is_run_and_read(tmp_path, study_folder):
    out = tmp_path / "a?b#c%d e"  # not a URI: SQLite is handed the folder's name quoted
    assert_same_study(hormodular.study(write_study(tmp_path, SMALL_STUDY), out, workers=1),
                      hormodular.load_study(study_folder))


# A study of 40 generations that signals itself after the third generation of its only run.
INTERRUPTED_STUDY = textwrap.dedent("""
    import os, signal, sys
    import hormodular

    def progress(record):
        if record["generation"] == 3 and not record["run_finished"]:
            os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C, while the next generation is evaluated
    try:
        hormodular.study(sys.argv[1], sys.argv[2], workers=2, progress=progress)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(3)
    print("finished", flush=True)
    """)


def test_ctrl_c_stops_a_study_which_then_resumes_to_the_uninterrupted_result(tmp_path):
    long = dict(SMALL_STUDY, seeds=[3], evolve={"population": 6, "generations": 40, "eval_time": 0.5})
    file = write_study(tmp_path, long)
    out = tmp_path / "out"
    child = subprocess.run([sys.executable, "-c", INTERRUPTED_STUDY, str(file), str(out)], capture_output=True,
                           text=True, timeout=300)
    assert child.returncode == 3 and child.stdout.strip() == "KeyboardInterrupt", (child.stdout, child.stderr)
    stopped = hormodular.load_study(out)
    assert stopped.runs["status"].tolist() == ["running"]
    assert 3 <= len(stopped.generations) < 41
    # The folder is not left locked, and the resumed study is the uninterrupted one.
    resumed = hormodular.study(file, out, resume=True, workers=1)
    assert resumed.runs["status"].tolist() == ["done"] and len(resumed.generations) == 41
    assert_same_study(resumed, hormodular.study(file, tmp_path / "whole", workers=1))


# ---- StudyTables.to_pandas ---------------------------------------------------------------------------

def test_to_pandas_gives_every_table_as_a_data_frame_with_its_columns(study_folder):
    pandas = pytest.importorskip("pandas", reason="python3-pandas is not installed")
    tables = hormodular.load_study(study_folder)
    frames = tables.to_pandas()
    assert list(frames) == ["cells", "runs", "generations", "best_genotypes"]
    for name, frame in frames.items():
        table = getattr(tables, name)
        assert isinstance(frame, pandas.DataFrame)
        assert list(frame.columns) == list(table.dtype.names) and len(frame) == len(table)
    assert frames["runs"]["best_cm_s"].tolist() == tables.runs["best_cm_s"].tolist()
    assert frames["runs"]["seed"].dtype == np.int64 and frames["cells"]["name"].tolist() == tables.cells["name"].tolist()
    assert all(np.array_equal(a, b) for a, b in zip(frames["best_genotypes"]["genotype"],
                                                    tables.best_genotypes["genotype"]))
    # What a user does with it: the median best speed of each cell.
    runs = frames["runs"].merge(frames["cells"], left_on="cell_id", right_on="id", suffixes=("", "_cell"))
    assert runs.groupby("name")["best_cm_s"].median().to_dict() == \
        {"multidof-7-tripod/sinusoid/flat": float(np.median(tables.runs["best_cm_s"]))}


def test_without_pandas_hormodular_imports_and_to_pandas_says_what_to_install(study_folder, monkeypatch):
    code = textwrap.dedent("""
        import sys
        sys.modules["pandas"] = None  # as if python3-pandas were not installed
        import hormodular
        assert "pandas" not in [m for m in sys.modules if sys.modules[m] is not None]
        tables = hormodular.load_study(sys.argv[1])
        try:
            tables.to_pandas()
        except ModuleNotFoundError as e:
            print(e)
        """)
    child = subprocess.run([sys.executable, "-c", code, str(study_folder)], capture_output=True, text=True)
    assert child.returncode == 0, child.stderr
    assert "to_pandas() needs pandas" in child.stdout and "install python3-pandas" in child.stdout
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ModuleNotFoundError, match="python3-pandas"):
        hormodular.load_study(study_folder).to_pandas()


# ---- hormodular.load_genotype ------------------------------------------------------------------------

def test_load_genotype_reads_what_save_genotype_writes_gene_for_gene(tmp_path):
    rng = np.random.default_rng(3)
    lower, upper = hormodular.default_bounds(TRIPOD)
    genes = rng.uniform(lower, upper)
    hormodular.save_genotype(tmp_path / "g.genotype", genes)
    loaded = hormodular.load_genotype(tmp_path / "g.genotype")
    assert loaded.dtype == np.float64 and np.array_equal(loaded, genes)
    with pytest.warns(UserWarning, match=r"multidof-7-tripod.genotype:3: module 1: \|O\| \+ A exceeds 90"):
        shipped = hormodular.load_genotype(os.path.join(SOURCE, "gaits", "thesis", "multidof-7-tripod.genotype"))
    assert shipped.shape == (22,) and shipped[-1] > 0
    (tmp_path / "cpg.genotype").write_text("# a cpg genotype\n10 0 0 1.5\n20 5 90 0.5\n% f\n1.25\n")
    assert hormodular.load_genotype(str(tmp_path / "cpg.genotype"), gait_model="cpg").tolist() == \
        [10, 0, 0, 1.5, 20, 5, 90, 0.5, 1.25]


def test_load_genotype_names_the_file_and_line_of_a_mistake(tmp_path):
    file = tmp_path / "bad.genotype"
    for text, message in (("10 0 0\n10 x 0\n1\n", r"bad.genotype:2: \"x\" is not a number"),
                          ("10 0 0 1\n1\n", r"bad.genotype:1: module 0: expected 3 numbers \(A O Phi: gait model "
                                             r"sinusoid\), found 4"),
                          ("10 0 0\n10 0 0\n", r"bad.genotype:2: the last line must hold the frequency f alone"),
                          ("# nothing\n", "bad.genotype: the genotype is empty"),
                          ("10 0 0\n-1\n", r"bad.genotype:2: frequency f"),
                          ("10 0 0\n1\n", None)):
        file.write_text(text)
        if message is None:
            assert hormodular.load_genotype(file).tolist() == [10, 0, 0, 1]
            continue
        with pytest.raises(hormodular.Error, match=message):
            hormodular.load_genotype(file)
    with pytest.raises(hormodular.Error, match="missing.genotype: cannot open"):
        hormodular.load_genotype(tmp_path / "missing.genotype")
    with pytest.raises(hormodular.Error, match="is a folder, not a file"):
        hormodular.load_genotype(tmp_path)
    with pytest.raises(hormodular.Error, match='gait_model: "square" is not a gait model'):
        hormodular.load_genotype(file, gait_model="square")
    with pytest.raises(TypeError, match="^path must be a path"):
        hormodular.load_genotype(3)
    with pytest.raises(TypeError, match="^gait_model must be"):
        hormodular.load_genotype(file, gait_model=None)
    file.write_text("80 30 0\n1\n")  # |O| + A beyond the joint's range: a warning, as the CLI's
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert hormodular.load_genotype(file).tolist() == [80, 30, 0, 1]
    assert any("bad.genotype:1: module 0: |O| + A exceeds 90" in str(w.message) for w in caught)
    assert all(w.filename == __file__ for w in caught)  # the warning points at the caller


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


BODY_STUDY = {"name": "py-bodies", "seeds": [3], "gait_models": ["cpg"],
              "bodies": [{"name": "evolved", "modules": "2:4", "bodies": 4, "population": 2, "batch": 2,
                          "inner_budget": 10, "inner_population": 5, "eval_time": 1}]}


def test_load_study_reads_a_study_of_a_body_cell_its_best_gait_as_genes(tmp_path):
    records = []
    tables = hormodular.study(write_study(tmp_path, BODY_STUDY), tmp_path / "out", workers=1, progress=records.append)
    assert_same_study(tables, hormodular.load_study(tmp_path / "out"))
    assert tables.cells["name"].tolist() == ["bodies/evolved"] and tables.cells["robot_file"].tolist() == [""]
    assert tables.runs["folder"].tolist() == ["runs/bodies/evolved/3"] and tables.runs["status"].tolist() == ["done"]
    assert records[-1]["run_finished"] and records[-1]["bodies_done"] == records[-1]["bodies"] == 4
    # The run is an evolve-body run; the best genotype is its best body's gait, key by key, then f.
    run = hormodular.load_bodies(tmp_path / "out" / "runs/bodies/evolved/3")
    best = run.bodies[run.bodies["id"] == run.best()][0]
    assert tables.runs["best_cm_s"][0] == best["score"]
    gait = best["gait"] if isinstance(best["gait"], dict) else json.loads(best["gait"])
    genes = [v for row in gait["sets"] for v in row["params"]] + [gait["frequency"]]
    assert tables.best_genotypes["genotype"][0].tolist() == genes
