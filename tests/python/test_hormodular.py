# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python module against the CLI: the same inputs give the same numbers, bit for bit."""
import csv
import io
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import hormodular
from skips import NO_OPENGL, skip_or_fail

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
QUAD = os.path.join(SOURCE, "robots", "multidof-9-quad.xml")
THESIS_GAITS = os.path.join(SOURCE, "gaits", "thesis")
TRIPOD_GENOTYPE = os.path.join(SOURCE, "gaits", "thesis", "multidof-7-tripod.genotype")
TREE_GAITS = os.path.join(SOURCE, "gaits", "tree")
# What depends on the machine, not on the inputs.
TIMINGS = {"wall_time_s", "cpu_time_s", "sim_seconds_per_cpu_second", "peak_memory_mib"}


def cli(*args):
    run = subprocess.run([BINARY, *args], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return run.stdout


def without_timings(report):
    return {k: v for k, v in report.items() if k not in TIMINGS}


def genes_of(path):
    rows = [line.split() for line in open(path, encoding="utf-8") if line.strip() and not line.startswith("#")]
    return np.array([float(x) for row in rows for x in row])


def test_a_robot_is_what_inspect_json_prints():
    robot = hormodular.Robot.from_file(TRIPOD)
    expected = json.loads(cli("inspect", "--json", TRIPOD))
    assert robot.name == expected["name"] == "MultiDof-7-tripod"
    for module, want in zip(robot.modules, expected["modules"], strict=True):
        assert module.index == want["index"] and module.local_id == want["local_id"]
        assert list(module.orientation) == want["orientation"]
        assert [(c.connector, c.other, c.other_connector, c.rotation) for c in module.connections] == [
            (c["connector"], c["module"], c["remote_connector"], c["rotation"]) for c in want["connections"]]
    assert robot.local_ids == [m["local_id"] for m in expected["modules"]]
    assert len(robot.connections) == 6  # a tree of 7 modules
    for c in robot.connections:
        back = [b for b in robot.modules[c.other].connections if b.other == c.module and b.connector == c.other_connector]
        assert back and back[0].other_connector == c.connector and c.rotation in (0, 1, 2, 3)
    mjcf = robot.to_mjcf(hormodular.Settings(friction=0.5))
    assert "<mujoco model=\"MultiDof-7-tripod\"" in mjcf and "friction=\"0.5 " in mjcf
    assert f"{robot.signature:016x}" == json.loads(cli("discover", TRIPOD, "--protocol", "tree", "--json"))[
        "configuration"]


def test_a_bad_robot_file_raises_with_file_and_line(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text(open(TRIPOD, encoding="utf-8").read().replace("</Module>", "</Modul>", 1))
    with pytest.raises(hormodular.Error, match=re.escape(str(bad)) + r":[0-9]+: "):
        hormodular.load_robot(bad)
    with pytest.raises(hormodular.Error, match="no-such.xml"):
        hormodular.simulate(tmp_path / "no-such.xml", time=1)


def test_simulate_with_hormones_equals_the_cli(tmp_path):
    result = hormodular.simulate(TRIPOD, gaits=THESIS_GAITS, time=3, comm_period=0.05, sample_period=0.1)
    assert isinstance(result, hormodular.SimulationReport) and "SimulationReport(robot='MultiDof-7-tripod'" in repr(result)
    assert result.modules[0].role is hormodular.Role.HEAD and result.modules[0].local_id == 31466
    trajectory = tmp_path / "t.csv"
    expected = json.loads(cli("simulate", TRIPOD, "--gaits", THESIS_GAITS, "--time", "3", "--comm-period", "0.05",
                              "--json", "--trajectory", str(trajectory), "--sample-period", "0.1"))
    assert without_timings(result.report) == without_timings(expected)
    assert result.distance == expected["distance_m"] > 0.01
    assert result.report["discovery_steps"] == 4
    rows = list(csv.reader(io.StringIO(trajectory.read_text())))[1:]
    table = np.array([[float(x) for x in row] for row in rows])
    assert result.time.shape == (31,) and result.centre.shape == (31, 3) and result.joint_angles.shape == (31, 7)
    assert np.array_equal(result.time, table[:, 0])
    assert np.array_equal(result.centre, table[:, 1:4])
    assert np.array_equal(result.joint_angles, table[:, 4:])


def test_simulate_open_loop_from_an_array_equals_the_cli_with_the_file():
    genes = genes_of(TRIPOD_GENOTYPE)
    settings = hormodular.Settings(friction=0.9)
    from_array = hormodular.simulate(TRIPOD, genes, time=2, sample_period=None, settings=settings)
    from_file = hormodular.simulate(TRIPOD, TRIPOD_GENOTYPE, time=2, sample_period=None, settings=settings)
    expected = json.loads(cli("simulate", TRIPOD, "--open-loop", "--params", TRIPOD_GENOTYPE, "--time", "2",
                              "--friction", "0.9", "--json"))
    assert without_timings(from_array.report) == without_timings(expected) == without_timings(from_file.report)
    assert from_array.time is None and expected["controller"] == "open-loop"


def test_options_have_the_clis_rules_and_messages():
    for value in (float("nan"), float("inf"), 0, -1, 1e300):
        with pytest.raises(hormodular.Error, match=r"^time: .*expected a number in \(0, 1000000\] s"):
            hormodular.simulate(TRIPOD, gaits=THESIS_GAITS, time=value)
    with pytest.raises(hormodular.Error, match="^comm_period: nan is not a finite number"):
        hormodular.simulate(TRIPOD, gaits=THESIS_GAITS, time=1, comm_period=float("nan"))
    for name, value in (("imu_noise", 181), ("seed", -1), ("seed", 0.5), ("loss", 2), ("latency_ms", 1e300),
                        ("drift_ppm", float("inf")), ("control_period", 0), ("frequency", -1)):
        with pytest.raises(hormodular.Error, match=f"^{name}: "):
            hormodular.simulate(TRIPOD, gaits=THESIS_GAITS, time=1, **{name: value})
    # A typo is Python's TypeError, not a flag; a wrong type says which argument and what it got.
    with pytest.raises(TypeError, match="frcition"):
        hormodular.simulate(TRIPOD, time=1, frcition=0.5)
    with pytest.raises(TypeError, match=r"time must be a number, not \[1, 2\]"):
        hormodular.simulate(TRIPOD, time=[1, 2])
    with pytest.raises(TypeError, match="random_phase must be True or False, not 'yes'"):
        hormodular.simulate(TRIPOD, time=1, random_phase="yes")
    with pytest.raises(TypeError, match="settings must be a hormodular.Settings"):
        hormodular.simulate(TRIPOD, time=1, settings={"friction": 2})
    with pytest.raises(hormodular.Error, match="friction"):
        hormodular.Settings(friction=-1)
    with pytest.raises(TypeError):
        hormodular.Settings(friction="high")
    with pytest.raises(hormodular.Error, match="sample_period"):
        hormodular.simulate(TRIPOD, gaits=THESIS_GAITS, time=1, sample_period=-1)
    with pytest.raises(hormodular.Error, match="genotype:3: module 2: "):
        genes = genes_of(TRIPOD_GENOTYPE)
        genes[6] = 500  # module 2's amplitude
        hormodular.simulate(TRIPOD, genes, time=1)


def test_discover_equals_the_cli():
    for protocol in ("thesis", "tree"):
        assert hormodular.discover(QUAD, protocol=protocol).report == json.loads(
            cli("discover", QUAD, "--protocol", protocol, "--json"))
    with_gaits = hormodular.discover(TRIPOD, gaits=THESIS_GAITS)
    assert with_gaits.report == json.loads(cli("discover", TRIPOD, "--gaits", THESIS_GAITS, "--json"))
    assert with_gaits.discovery_steps == 4 and all(m.parameters for m in with_gaits.modules)
    lossy = hormodular.discover(TRIPOD, loss=0.2, latency_ms=30, drift_ppm=2000, random_phase=True, seed=4)
    assert lossy.report == json.loads(cli("discover", TRIPOD, "--loss", "0.2", "--latency-ms", "30", "--drift-ppm",
                                          "2000", "--random-phase", "--seed", "4", "--json"))
    assert lossy.transport["loss"] == 0.2
    threaded = hormodular.discover(TRIPOD, threads=True)
    assert threaded.report == json.loads(cli("discover", TRIPOD, "--threads", "--json"))


def test_evaluate_equals_simulate_and_does_not_depend_on_the_workers():
    genes = genes_of(TRIPOD_GENOTYPE)
    rng = np.random.default_rng(3)
    batch = np.vstack([genes] + [genes * rng.uniform(0.6, 1.0, genes.size) for _ in range(3)])
    one = hormodular.evaluate(TRIPOD, batch, eval_time=1.5, workers=1)
    two = hormodular.evaluate(TRIPOD, batch, eval_time=1.5, workers=2)
    assert one.shape == (4,) and np.array_equal(one, two)
    assert len(set(one.tolist())) == 4  # different gaits, different speeds
    alone = hormodular.simulate(TRIPOD, batch[2], time=1.5, sample_period=None)
    assert one[2] == alone.speed
    assert hormodular.genotype_dimension(TRIPOD) == batch.shape[1] == 22


def test_evaluate_rejects_bad_batches():
    genes = genes_of(TRIPOD_GENOTYPE)
    with pytest.raises(hormodular.Error, match="expected 22 genes"):
        hormodular.evaluate(TRIPOD, genes[:-1], eval_time=1)
    bad = np.vstack([genes, genes])
    bad[1, -1] = float("nan")
    with pytest.raises(hormodular.Error, match="genotypes row 1.*frequency"):
        hormodular.evaluate(TRIPOD, bad, eval_time=1)
    with pytest.raises(hormodular.Error, match="eval_time"):
        hormodular.evaluate(TRIPOD, genes, eval_time=0)
    with pytest.raises(hormodular.Error, match="workers"):
        hormodular.evaluate(TRIPOD, genes, eval_time=1, workers=0)


def test_evolve_reports_every_generation_and_writes_a_run_folder(tmp_path):
    seen = []
    out = tmp_path / "run"
    result = hormodular.evolve(TRIPOD, out, population=6, generations=2, eval_time=1, seed=5, workers=2,
                               progress=seen.append)
    with pytest.raises(hormodular.Error, match="robot file"):
        hormodular.evolve(hormodular.snake(3), tmp_path / "snake", population=6, generations=1)
    assert not (tmp_path / "snake").exists()
    assert [r["generation"] for r in seen] == [0, 1, 2]
    assert result["generations"] == 2 and result["folder"] == str(out)
    assert result["best_speed_cm_s"] == pytest.approx(max(r["best_cm_s"] for r in result["log"]))
    assert (out / "summary.json").exists() and (out / "best.genotype").exists()
    assert result["evaluations"] == seen[-1]["evaluations"] >= 18
    # The best genotype, an array of the folder's best.genotype, walks at the reported speed again.
    assert result["best_genotype"].shape == (22,)
    assert np.array_equal(result["best_genotype"], hormodular.load_genotype(out / "best.genotype"))
    for genotype in (out / "best.genotype", result["best_genotype"]):
        again = hormodular.simulate(TRIPOD, genotype, time=1, sample_period=None)
        assert again.speed == pytest.approx(result["best_speed_cm_s"], rel=1e-12)
    with pytest.raises(hormodular.Error, match="already"):
        hormodular.evolve(TRIPOD, out, population=6, generations=1, eval_time=1)


def test_the_readme_examples_run(tmp_path):
    """The Python blocks of the README and of the guides (but docs/python.md, which has its own test)."""
    pages = ["README.md"] + sorted(os.path.join("docs", name) for name in os.listdir(os.path.join(SOURCE, "docs"))
                                   if name.endswith(".md") and name != "python.md")
    blocks = [block for page in pages
              for block in re.findall(r"```python\n(.*?)```", open(os.path.join(SOURCE, page), encoding="utf-8").read(),
                                      re.S)]
    assert len(blocks) >= 2, "the README and the guides have lost their Python examples"
    env = dict(os.environ, MPLBACKEND="Agg")
    printed = ""
    for block in blocks:
        run = subprocess.run([sys.executable, "-c", block], cwd=SOURCE, capture_output=True, text=True, env=env)
        assert run.returncode == 0, block + run.stderr
        printed += run.stdout
    assert re.search(r"MultiDof-7-tripod: \d+\.\d+ cm/s", printed), printed  # the library's example
    assert re.search(r"rough:0\.02:0\.25:7 \d+\.\d+ -?\d", printed), printed  # the terrain's
    assert re.search(r"B\d+ walks \d+\.\d+ cm/s, as the run scored it", printed), printed  # docs/bodies.md's


def test_a_scenario_and_the_concurrent_transport_from_python_equal_the_cli():
    gaits = [os.path.join(SOURCE, "gaits", "tree"), os.path.join(SOURCE, "gaits", "reconfiguration")]
    scenario = os.path.join(SOURCE, "scenarios", "tripod-loses-tail.txt")
    result = hormodular.simulate(TRIPOD, gaits=gaits, scenario=scenario, time=12, sample_period=None)
    expected = json.loads(cli("simulate", TRIPOD, "--gaits", gaits[0], "--gaits", gaits[1], "--scenario", scenario,
                              "--time", "12", "--json"))
    assert without_timings(result.report) == without_timings(expected)
    assert [e["kind"] for e in result.report["events"]] == ["detach"]
    assert result.report["events"][0]["noticed_step"] is not None
    lossy = hormodular.simulate(TRIPOD, gaits=gaits[0], time=2, loss=0.1, drift_ppm=10000, random_phase=True,
                                seed=3, sample_period=None)
    assert without_timings(lossy.report) == without_timings(json.loads(cli(
        "simulate", TRIPOD, "--gaits", gaits[0], "--time", "2", "--loss", "0.1", "--drift-ppm", "10000",
        "--random-phase", "--seed", "3", "--json")))
    assert lossy.report["transport"]["loss"] == 0.1
    with pytest.raises(hormodular.Error, match="^loss: "):
        hormodular.simulate(TRIPOD, gaits=gaits[0], time=1, loss=2)


def test_what_python_cannot_take_is_refused_not_guessed():
    # time=None is no duration (it ran the 30 s default).
    with pytest.raises(TypeError, match="time must be a number, not None"):
        hormodular.simulate(TRIPOD, gaits=THESIS_GAITS, time=None)
    # A 2-D genotype is not one gait (it was flattened).
    genes = genes_of(TRIPOD_GENOTYPE)
    with pytest.raises(ValueError, match=r"shape \(2, 22\)"):
        hormodular.simulate(TRIPOD, np.vstack([genes, genes]), time=0.1)
    with pytest.raises(ValueError, match=r"got shape \(1, 2, 22\)"):
        hormodular.evaluate(TRIPOD, np.vstack([genes, genes])[np.newaxis], eval_time=0.1)
    # force="no" is not False (it meant force).
    with pytest.raises(TypeError, match="force must be True or False, not 'no'"):
        hormodular.evolve(TRIPOD, "/nonexistent/never-written", force="no")
    assert not os.path.exists("/nonexistent/never-written")


def test_the_cpg_gait_model_from_python_equals_the_cli(tmp_path):
    drifting = dict(gait_model="cpg", drift_ppm=10000, random_phase=True, loss=0.1, time=20)
    run = hormodular.simulate(TRIPOD, gaits=TREE_GAITS, sample_period=None, **drifting)
    cli = json.loads(subprocess.run([BINARY, "simulate", TRIPOD, "--gaits", TREE_GAITS, "--gait-model", "cpg",
                                     "--drift-ppm", "10000", "--random-phase", "--loss", "0.1", "--time", "20",
                                     "--json"], capture_output=True, text=True, check=True).stdout)
    assert without_timings(run.report) == without_timings(cli)  # the whole report, not one number
    assert run.report["gait_model"] == "cpg"
    assert run.report["phase_locking"]["locked_at_s"] is not None
    assert run.report["phase_locking"]["max_error_deg"] <= 10
    with pytest.raises(hormodular.Error, match="not a gait model"):
        hormodular.simulate(TRIPOD, gaits=TREE_GAITS, gait_model="square", time=1)
    with pytest.raises(ValueError, match="gait_model: the value is empty"):  # as the CLI, never the default
        hormodular.simulate(TRIPOD, gaits=TREE_GAITS, gait_model="", time=1)
    # Evolved as a cpg on drifting clocks: the folder records the model and its tables hold K.
    out = tmp_path / "cpg"
    result = hormodular.evolve(TRIPOD, out, population=6, generations=1, eval_time=1, seed=2, gait_model="cpg",
                               drift_ppm=5000, random_phase=True)
    assert (out / "gait-model.txt").read_text().split()[-1] == "cpg"
    assert result["best_genotype"].shape == (4 * 7 + 1,)  # A O Phi K per module, then f
    assert np.array_equal(result["best_genotype"], hormodular.load_genotype(out / "best.genotype", gait_model="cpg"))
    table = out / "multidof-7-tripod.txt"  # the tree protocol's table: ID A O Phi K for every key
    rows = [line.split() for line in table.read_text().splitlines() if line.strip() and not line.startswith("#")]
    assert "Columns: ID A O Phi K" in table.read_text() and rows and all(len(row) == 5 for row in rows)
    with pytest.raises(TypeError):
        hormodular.evolve(TRIPOD, tmp_path / "x", population=6, generations=1, random_phase="yes")


def test_the_python_guide_runs():
    guide = open(os.path.join(SOURCE, "docs", "python.md"), encoding="utf-8").read()
    blocks = re.findall(r"```python\n(.*?)```", guide, re.S)
    assert len(blocks) >= 8, "the guide lost its examples"
    run = subprocess.run([sys.executable, "-c", "\n".join(blocks)], cwd=SOURCE, capture_output=True, text=True)
    last_line = (run.stderr.strip().splitlines() or [""])[-1]
    if run.returncode != 0 and re.match(rf"\S*Error: {NO_OPENGL}", last_line):
        skip_or_fail(last_line)  # the guide renders; this machine cannot
    assert run.returncode == 0, run.stderr
    out = run.stdout
    ids = re.search(r"local IDs found: (\[.*\])\nlocal IDs of the file: (\[.*\])", out)
    assert ids and ids.group(1) == ids.group(2), out  # the Python program discovered the robot
    m = re.search(r"Python controller (\S+) m, open loop (\S+) m", out)
    assert m and m.group(1) == m.group(2), out
    assert re.search(r"frame \(120, 160, 3\) uint8", out), out
    assert "time: -1 is out of range" in out and "frcition" in out, out
    assert re.search(r"^two bodies: \[[-\d. ]+\] True$", out, re.M), out  # evaluate(pairs=...): the tripod's as alone
    assert re.search(r"^evaluated again: -?\d+\.\d\d cm/s, as the run said: True$", out, re.M), out
    assert 'bad.genotype:2: "x" is not a number' in out, out  # load_genotype names the file and line
    assert "gait models: ['cpg', 'cpg-feedback', 'sinusoid']" in out, out  # the registries
    assert "slope's form: slope:DEG[:AZIMUTH_DEG]" in out and re.search(r"fitness speed: \d+\.\d\d cm/s", out), out
    finished = re.findall(r"^run (\d)/4: multidof-7-tripod/(\S+)/flat seed (\d) \d+\.\d\d cm/s$", out, re.M)
    assert finished == [("1", "sinusoid", "1"), ("2", "sinusoid", "2"), ("3", "cpg", "1"), ("4", "cpg", "2")], out
    medians = re.search(r"^gait_model\ncpg +(\d+\.\d+)\nsinusoid +(\d+\.\d+)$", out, re.M)  # to_pandas()
    assert medians and all(float(m) > 0 for m in medians.groups()), out
