# SPDX-License-Identifier: GPL-3.0-or-later
"""`hormodular evolve` and hormodular.evolve are two faces of one evolution request
(src/evolve_request): every option on both, in one table, and the same run from either."""
import dataclasses
import inspect
import json
import os
import re
import subprocess

import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")

# Every option of an evolution: its CLI spelling and its Python keyword ("settings.FIELD": a field
# of hormodular.Settings). None on one side only where that face cannot have it, and why.
OPTIONS = [
    ("ROBOT", "robot"),
    ("--out", "out"),
    ("--resume", "resume"),
    ("--algorithm", "algorithm"),
    ("--population", "population"),
    ("--generations", "generations"),
    ("--eval-time", "eval_time"),
    ("--seed", "seed"),
    ("--bounds", "bounds"),
    ("--protocol", "protocol"),
    ("--gait-model", "gait_model"),
    ("--loss", "loss"),
    ("--duplicate", "duplicate"),
    ("--latency-ms", "latency_ms"),
    ("--drift-ppm", "drift_ppm"),
    ("--random-phase", "random_phase"),
    ("--workers", "workers"),
    ("--force", "force"),
    ("--physics", "settings"),  # Settings.preset(name)
    ("--settings", "settings"),  # a Settings made in code rather than read from a file
    ("--module", "settings.module"),
    ("--dt", "settings.timestep_s"),
    ("--friction", "settings.friction"),
    ("--torque-limit", "settings.torque_limit_nm"),
    ("--speed-limit", "settings.speed_limit_rad_s"),
    ("--position-gain", "settings.position_gain"),
    ("--velocity-gain", "settings.velocity_gain"),
    ("--armature", "settings.armature_kg_m2"),
    ("--contact-time-constant", "settings.contact_time_constant_s"),
    ("--solver-iterations", "settings.solver_iterations"),
    ("--terrain", "terrain"),
    ("--aggregate", "aggregate"),
    ("--terrain-seeds", "terrain_seeds"),
    ("--fitness", "fitness"),
    ("--objectives", "objectives"),
]
ONE_FACE_ONLY = {
    "--mpi": "MPI ranks are processes mpirun starts, each running the CLI's evolve",
    "--no-video": "Python draws no pictures (hormodular plot and render() do)",
    "progress": "the CLI prints every generation; Python calls progress(record)",
}


def cli_flags():
    help_text = subprocess.run([BINARY, "evolve", "--help"], capture_output=True, text=True, check=True).stdout
    flags = set()
    for line in help_text.splitlines():
        flags.update(re.findall(r"(?:^|,)(--[a-z][a-z-]*)", line.strip()))
    return flags - {"--help"}


def test_every_cli_flag_is_in_the_table():
    listed = {cli for cli, _ in OPTIONS} | {k for k in ONE_FACE_ONLY if k.startswith("--")}
    assert cli_flags() == listed - {"ROBOT"}


def test_every_python_keyword_is_in_the_table():
    keywords = set(inspect.signature(hormodular.evolve).parameters)
    listed = {python.split(".")[0] for _, python in OPTIONS} | {k for k in ONE_FACE_ONLY if not k.startswith("--")}
    assert keywords == listed


def test_the_settings_fields_the_table_names_exist():
    fields = {f.name for f in dataclasses.fields(hormodular.Settings)}
    for cli, python in OPTIONS:
        if python.startswith("settings."):
            assert python.split(".", 1)[1] in fields, cli


def test_the_shared_option_list_is_the_table():
    """src/evolve_request's evolveOptions(): the list the CLI checks its flags against at start-up
    and a resumed run refuses changes by."""
    shared = {"--" + name for name, _ in hormodular._core.evolve_options()}
    assert shared == {cli for cli, _ in OPTIONS if cli != "ROBOT"} | {k for k in ONE_FACE_ONLY if k.startswith("--")}
    how_it_runs = {"--" + name for name, shapes in hormodular._core.evolve_options() if not shapes}
    assert how_it_runs == {"--workers", "--mpi", "--no-video"}


def run_json(folder):
    with open(os.path.join(folder, "run.json"), encoding="utf-8") as f:
        run = json.load(f)
    run.pop("robot_file", None)
    return run


def test_both_faces_make_the_same_run(tmp_path):
    """The same options (duplicate too, which Python's evolve once lacked) give the same run.json
    and the same best speed."""
    cli = subprocess.run([BINARY, "evolve", TRIPOD, "--out", str(tmp_path / "cli"), "--population", "6",
                          "--generations", "1", "--eval-time", "0.5", "--seed", "3", "--workers", "2", "--loss", "0.1",
                          "--duplicate", "0.2", "--gait-model", "cpg", "--no-video", "--bounds", "K=0:5"],
                         capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr
    python = hormodular.evolve(TRIPOD, tmp_path / "python", population=6, generations=1, eval_time=0.5, seed=3,
                               workers=2, loss=0.1, duplicate=0.2, gait_model="cpg", bounds="K=0:5")
    assert run_json(tmp_path / "python") == run_json(tmp_path / "cli")
    assert f"best speed {python['best_speed_cm_s']:.2f} cm/s" in cli.stdout


def test_a_resumed_run_keeps_its_options_on_both_faces(tmp_path):
    out = tmp_path / "run"
    first = hormodular.evolve(TRIPOD, out, population=6, generations=1, eval_time=0.5, seed=4)
    again = hormodular.evolve(resume=out, workers=2)
    assert again["best_speed_cm_s"] == first["best_speed_cm_s"] and again["generations"] == 1
    with pytest.raises(hormodular.Error, match=r"^population: the run in .* keeps what it was started with .*"
                                               r"resume continues it as it is: drop population, or start a new "
                                               r"run with out$"):
        hormodular.evolve(resume=out, population=8)
    with pytest.raises(hormodular.Error, match=r"^duplicate: "):
        hormodular.evolve(resume=out, duplicate=0.5)
    with pytest.raises(hormodular.Error, match=r"^resume DIR continues a run in DIR; drop out$"):
        hormodular.evolve(TRIPOD, tmp_path / "other", resume=out)
    cli = subprocess.run([BINARY, "evolve", "--resume", str(out), "--duplicate", "0.5"], capture_output=True, text=True)
    assert cli.returncode != 0 and cli.stderr.startswith("error: --duplicate: the run in "), cli.stderr
    with pytest.raises(hormodular.Error) as taken:  # a new run into it, as each face spells the way out
        hormodular.evolve(TRIPOD, out, population=6, generations=1, eval_time=0.5)
    assert str(taken.value) == (f"{out}: this folder already holds an evolution run: continue it with "
                                f"resume=\"{out}\", or start over with force=True")
    cli = subprocess.run([BINARY, "evolve", TRIPOD, "--out", str(out), "--population", "6", "--generations", "1"],
                         capture_output=True, text=True)
    assert cli.returncode != 0 and (f"{out}: this folder already holds an evolution run: continue it with --resume "
                                    f"{out}, or start over with --force") in cli.stderr, cli.stderr
    with pytest.raises(TypeError, match="needs a robot and out=DIR for a new run, or resume=DIR"):
        hormodular.evolve(TRIPOD)


def test_evolve_errors_name_the_keyword(tmp_path):
    with pytest.raises(hormodular.Error, match=r"^loss, duplicate, latency_ms, drift_ppm and random_phase: the thesis "
                                               r"protocol does not run on the concurrent transport"):
        hormodular.evolve(TRIPOD, tmp_path / "run", protocol="thesis", duplicate=0.1, population=6, generations=1)
    with pytest.raises(hormodular.Error, match=r"^duplicate: "):
        hormodular.evolve(TRIPOD, tmp_path / "run", duplicate=2, population=6, generations=1)
    with pytest.raises(hormodular.Error, match=r"^gait_model: \"walk\" is not a gait model"):
        hormodular.evolve(TRIPOD, tmp_path / "run", gait_model="walk", population=6, generations=1)
    with pytest.raises(TypeError, match="duplicate must be a number"):
        hormodular.evolve(TRIPOD, tmp_path / "run", duplicate="a lot")
