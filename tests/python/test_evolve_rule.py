# SPDX-License-Identifier: GPL-3.0-or-later
"""hormodular.evolve_rule, load_rule and Rule: rule training from Python, the same run as the CLI's,
resumed equal to a run never stopped; rule files read, evaluated and written; bad options refused
in Python's words."""
import math
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
TINY = dict(random_bodies="2:3:5:1", random_test_bodies="1:4:4:2", hidden=2, population=5, generations=2,
            eval_time=2, seed=3)
CLI_TINY = ["--random-bodies", "2:3:5:1", "--random-test-bodies", "1:4:4:2", "--hidden", "2", "--population", "5",
            "--generations", "2", "--eval-time", "2", "--seed", "3", "--no-plot"]


def without_times(log):
    return [tuple(row)[:-1] for row in log]  # every column but elapsed_s


def test_evolve_rule_is_the_clis_run_and_its_best_walks_as_logged(tmp_path):
    records = []
    run = hormodular.evolve_rule(tmp_path / "py", workers=2, progress=records.append, **TINY)
    assert [r["generation"] for r in records] == [1, 2] and records[-1]["generations"] == 2
    assert list(run.log["generation"]) == [0, 1, 2] and list(run.log["evaluations"]) == [1, 6, 11]
    assert run.fitness_cm_s == max(run.log["best_cm_s"]) and run.fitness_cm_s > 0
    assert np.all(np.isfinite(run.log["test_mean_cm_s"]))
    assert run.run["random_bodies"] == "2:3:5:1" and run.run["parameters"] == len(run.best.parameters)
    assert run.best == hormodular.load_rule(run.best_rule) and run.best.hidden == 2
    subprocess.run([BINARY, "evolve-rule", "--out", str(tmp_path / "cli"), *CLI_TINY], check=True,
                   capture_output=True)
    cli = hormodular.load_rule_run(tmp_path / "cli")
    assert without_times(cli.log) == without_times(run.log)
    assert open(cli.best_rule).read() == open(run.best_rule).read()
    # The best rule walks its training bodies at the fitness the log gives it.
    bodies = sorted(os.path.join(run.folder, "bodies", f) for f in os.listdir(os.path.join(run.folder, "bodies"))
                    if f.startswith("train-"))
    speeds = [hormodular.simulate(b, gait_model="rule:" + run.best_rule, time=2).speed_cm_s for b in bodies]
    assert math.isclose(np.mean(speeds), run.fitness_cm_s, rel_tol=1e-9, abs_tol=1e-9), speeds
    frame = run.to_pandas()
    assert list(frame["generation"]) == [0, 1, 2]


def test_a_resumed_run_is_the_run_never_stopped(tmp_path):
    whole = hormodular.evolve_rule(tmp_path / "whole", **{**TINY, "generations": 3})
    hormodular.evolve_rule(tmp_path / "part", **TINY)
    with pytest.raises(hormodular.Error, match="hidden"):
        hormodular.evolve_rule(resume=tmp_path / "part", hidden=3)
    with pytest.raises(hormodular.Error, match="more, not fewer"):
        hormodular.evolve_rule(resume=tmp_path / "part", generations=1)
    resumed = hormodular.evolve_rule(resume=tmp_path / "part", generations=3)
    assert without_times(resumed.log) == without_times(whole.log)
    assert resumed.best == whole.best
    again = hormodular.evolve_rule(resume=tmp_path / "part")  # nothing left to do
    assert len(again.log) == 4
    with pytest.raises(TypeError, match="one of them"):
        hormodular.evolve_rule(tmp_path / "x", resume=tmp_path / "part")
    with pytest.raises(TypeError, match="one of them"):
        hormodular.evolve_rule()
    with pytest.raises(hormodular.Error, match="resume: .*no rule-evolution run") as caught:
        hormodular.evolve_rule(resume=tmp_path / "nothing")
    assert "--resume" not in str(caught.value)
    with pytest.raises(hormodular.Error, match="holds a run"):
        hormodular.evolve_rule(tmp_path / "part", **TINY)
    assert len(hormodular.evolve_rule(tmp_path / "part", force=True, **TINY).log) == 3


def test_ctrl_c_stops_it_and_leaves_a_run_to_resume(tmp_path):
    folder = tmp_path / "long"
    code = textwrap.dedent(f"""
        import hormodular
        try:
            hormodular.evolve_rule({str(folder)!r}, random_bodies="2:3:4:1", hidden=2, population=16,
                                   generations=100000, eval_time=30, workers=2,
                                   progress=lambda r: print("generation", r["generation"], flush=True))
        except KeyboardInterrupt:
            print("KeyboardInterrupt", flush=True)
            raise SystemExit(3)
        print("finished", flush=True)
        """)
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "generation 1", child.stderr.read()
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert child.returncode == 3 and out.strip().splitlines()[-1] == "KeyboardInterrupt", (out, err)
    run = hormodular.load_rule_run(folder)  # the generations done are kept
    assert len(run.log) >= 2 and run.run["generations"] == 100000


def test_a_test_body_that_trains_too_is_a_warning(tmp_path):
    body = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
    with pytest.warns(UserWarning, match="is also training body"):
        hormodular.evolve_rule(tmp_path / "run", bodies=[body], test_bodies=body, hidden=0, population=5,
                               generations=1, eval_time=1)


@pytest.mark.parametrize("options, words", [
    (dict(population=4), "population"), (dict(population=float("nan")), "population"),
    (dict(population=1e300), "population"), (dict(population=-1), "population"), (dict(hidden=-1), "hidden"),
    (dict(hidden=33), "hidden"), (dict(hidden=1.5), "hidden"), (dict(generations=0), "generations"),
    (dict(generations=float("inf")), "generations"), (dict(seed=-1), "seed"), (dict(eval_time=0), "eval_time"),
    (dict(eval_time=float("nan")), "eval_time"), (dict(eval_time=1e300), "eval_time"), (dict(sigma=0), "sigma"),
    (dict(sigma=-1), "sigma"), (dict(sigma=float("inf")), "sigma"), (dict(aggregate="max"), "aggregate"),
    (dict(aggregate=""), "aggregate"), (dict(random_bodies=""), "random_bodies"),
    (dict(random_bodies="2:5:3:1"), "random_bodies"), (dict(random_bodies="0:3:5:1"), "random_bodies"),
    (dict(random_bodies="nan:3:5:1"), "random_bodies"), (dict(random_bodies="1e300:3:5:1"), "random_bodies"),
    (dict(random_test_bodies="2:3"), "random_test_bodies"), (dict(random_bodies=None), "no training bodies"),
    (dict(bodies=["/nonexistent.xml"]), "nonexistent"), (dict(start="/nonexistent.rule"), "nonexistent"),
    (dict(bodies=[""]), "cannot")])
def test_bad_options_are_refused_in_pythons_words_and_write_nothing(tmp_path, options, words):
    with pytest.raises(hormodular.Error, match=words) as caught:
        hormodular.evolve_rule(tmp_path / "run", **{**TINY, **options})
    assert "--" not in str(caught.value)  # Python's names, not the CLI's flags
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("options, words", [
    (dict(population="5"), "population"), (dict(hidden=None), "hidden"), (dict(hidden=True), "hidden"),
    (dict(eval_time=[2]), "eval_time"), (dict(random_bodies=2), "random_bodies"), (dict(aggregate=1), "aggregate"),
    (dict(bodies=[1]), "bodies"), (dict(bodies=3), "bodies"), (dict(start=1), "start"), (dict(workers="2"), "workers"),
    (dict(workers=True), "workers"), (dict(progress=1), "progress"), (dict(force="yes"), "force")])
def test_wrong_types_are_type_errors_naming_the_argument(tmp_path, options, words):
    with pytest.raises(TypeError, match=words):
        hormodular.evolve_rule(tmp_path / "run", **{**TINY, **options})
    assert not (tmp_path / "run").exists()


def test_workers_out_of_range_is_an_error(tmp_path):
    for workers in (0, -1, 1e300, float("nan")):
        with pytest.raises(hormodular.Error, match="workers"):
            hormodular.evolve_rule(tmp_path / "run", workers=workers, **TINY)


def test_a_rule_reads_evaluates_and_writes_back_to_the_same_bits(tmp_path):
    shipped = hormodular.load_rule()
    assert isinstance(shipped.parameters, np.ndarray) and 0.25 <= shipped.frequency_hz <= 2
    assert shipped.to_text("a copy").startswith("# a copy")
    shipped.save(tmp_path / "copy.rule")
    assert hormodular.load_rule(tmp_path / "copy.rule") == shipped
    assert shipped.to_text() == hormodular.load_rule(tmp_path / "copy.rule").to_text()
    # A linear rule (docs: frequency, then each output's 18 input weights and bias): zero weights
    # swing 45° in phase with the parent at 1.125 Hz; one weight lags a module on its parent's left.
    names = hormodular.Rule.input_names()
    assert len(names) == 18
    parameters = np.zeros(1 + 4 * 19)
    parameters[1 + 2 * 19 + names.index("from_left")] = math.atanh(0.5)  # the lag's row: 180° · tanh(y)
    rule = hormodular.Rule(0, parameters)
    assert rule.frequency_hz == pytest.approx(1.125) and rule.hidden == 0
    assert np.array_equal(rule.parameters, parameters)
    left = rule.evaluate(parent_connector="left", own_connector="front", children=0)
    assert left == pytest.approx({"amplitude_deg": 45, "offset_deg": 0, "lag_deg": 90, "coupling": 10})
    assert rule.evaluate(parent_connector="right", own_connector="front")["lag_deg"] == 0
    assert rule.evaluate(root=True, children=3, subtree_height=2)["lag_deg"] == 0
    place = dict(children=0, parent_connector=hormodular.Connector.LEFT, own_connector="front", rest_height=2)
    assert rule.evaluate(place) == rule.evaluate(**place)
    inputs = np.zeros(18)
    inputs[names.index("from_left")] = 1
    assert rule.evaluate(inputs) == pytest.approx(left)  # the network's inputs themselves
    rule.save(tmp_path / "lag.rule", comment="one weight")
    assert hormodular.load_rule(tmp_path / "lag.rule") == rule
    wide = hormodular.Rule(2, np.linspace(-1, 1, 123))
    assert hormodular.Rule(wide.hidden, wide.parameters) == wide and wide != rule


@pytest.mark.parametrize("call, error, words", [
    (lambda: hormodular.Rule(2, [0.0] * 5), hormodular.Error, "123"),
    (lambda: hormodular.Rule(0, [0.0] * 76 + [float("nan")]), hormodular.Error, "finite"),
    (lambda: hormodular.Rule(-1, []), hormodular.Error, "hidden"),
    (lambda: hormodular.Rule("2", []), TypeError, "hidden"),
    (lambda: hormodular.Rule(0, "abc"), TypeError, "parameters"),
    (lambda: hormodular.Rule(0, np.zeros((2, 2))), TypeError, "parameters"),
    (lambda: hormodular.load_rule(3), TypeError, "path"),
    (lambda: hormodular.load_rule("/nonexistent.rule"), hormodular.Error, "nonexistent.rule"),
    (lambda: hormodular.load_rule(TRIPOD), hormodular.Error, "multidof-7-tripod.xml:1"),
    (lambda: hormodular.load_rule().evaluate(children=-1), hormodular.Error, "children"),
    (lambda: hormodular.load_rule().evaluate(children=1.5), TypeError, "children"),
    (lambda: hormodular.load_rule().evaluate(rotation=4), hormodular.Error, "rotation"),
    (lambda: hormodular.load_rule().evaluate(root="yes"), TypeError, "root"),
    (lambda: hormodular.load_rule().evaluate(parent_connector="up"), hormodular.Error, "parent_connector"),
    (lambda: hormodular.load_rule().evaluate(parent_connector=1), TypeError, "parent_connector"),
    (lambda: hormodular.load_rule().evaluate(orientation=(0, 0)), TypeError, "orientation"),
    (lambda: hormodular.load_rule().evaluate(orientation=(0, 0, float("nan"))), hormodular.Error, "orientation"),
    (lambda: hormodular.load_rule().evaluate(wings=2), TypeError, "wings"),
    (lambda: hormodular.load_rule().evaluate([0.0] * 3), hormodular.Error, "18"),
    (lambda: hormodular.load_rule().evaluate(["a"] * 18), TypeError, "place"),
    (lambda: hormodular.load_rule().to_text(comment=3), TypeError, "comment"),
    (lambda: hormodular.load_rule().save("/nonexistent/x.rule"), hormodular.Error, "nonexistent")])
def test_bad_rules_and_places_are_refused(call, error, words):
    with pytest.raises(error, match=words):
        call()
