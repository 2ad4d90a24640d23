# SPDX-License-Identifier: GPL-3.0-or-later
"""A plugin's kinds (tests/plugin/test_kinds.cpp: a gait model, a terrain kind and a fitness
measure defined only there) through Python: the registries list them with their help, simulate
runs them, evolve runs them and resumes bit for bit, and the CLI makes the same run. Each case runs
in a fresh interpreter: a loaded plugin stays for the process' life."""
import json
import os
import subprocess
import sys
import textwrap

import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))
PLUGIN = os.environ.get("HORMODULAR_TEST_PLUGIN",
                        os.path.join(os.path.dirname(BINARY), "tests", "libhormodular_test_kinds_plugin.so"))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
GAITS = os.path.join(SOURCE, "gaits", "tree")
EVOLVE = dict(gait_model="square-wave", terrain="ridges:0.01:0.4", fitness="heading:90", population=8,
              generations=4, eval_time=1.0, seed=3, workers=1)


def python(code, env=None):
    """Runs `code` in a fresh interpreter with the plugin's path as PLUGIN; its last line of output, as JSON."""
    script = f"import hormodular, json\nPLUGIN = {PLUGIN!r}\nTRIPOD = {TRIPOD!r}\nGAITS = {GAITS!r}\n" + \
        textwrap.dedent(code)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=dict(os.environ, **(env or {})))
    return run


def test_the_plugins_kinds_are_listed_with_their_help_and_simulate_runs_them():
    run = python("""
        assert "square-wave" not in hormodular.gait_models()
        hormodular.load_plugin(PLUGIN)
        hormodular.load_plugin(PLUGIN)  # again: nothing happens
        r = hormodular.simulate(TRIPOD, gaits=GAITS, gait_model="square-wave", terrain="ridges:0.01:0.4",
                                fitness="heading:0", time=2, sample_period=None)
        print(json.dumps(dict(models=hormodular.gait_models(), terrains=hormodular.terrain_kinds(),
                              fitness=hormodular.fitness_measures(), plugins=hormodular.loaded_plugins(),
                              gait_model=r.gait_model, terrain=r.terrain, score=r.fitness)))
    """)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout.splitlines()[-1])
    assert out["models"]["square-wave"] == "a sinusoid squared off by its sharpness S (a test plugin's)"
    assert out["models"]["sinusoid"].startswith("the thesis'")
    assert out["terrains"]["ridges"][0] == "ridges:HEIGHT_M[:PERIOD_M]"
    assert out["fitness"]["heading"] == ["heading:DEG", "speed along the heading DEG (a test plugin's)", "cm/s", False]
    assert out["plugins"] == [os.path.realpath(PLUGIN)]
    assert (out["gait_model"], out["terrain"]) == ("square-wave", "ridges:0.01:0.4")
    assert out["score"]["name"] == "heading" and out["score"]["unit"] == "cm/s"
    cli = subprocess.run([BINARY, "--plugin", PLUGIN, "simulate", TRIPOD, "--gaits", GAITS, "--gait-model",
                          "square-wave", "--terrain", "ridges:0.01:0.4", "--fitness", "heading:0", "--time", "2",
                          "--json"], capture_output=True, text=True)
    assert cli.returncode == 0, cli.stdout + cli.stderr
    assert json.loads(cli.stdout)["fitness"] == out["score"]


def test_evolve_runs_the_plugins_kinds_as_the_cli_does_and_resumes_bit_for_bit(tmp_path):
    whole, stopped = tmp_path / "whole", tmp_path / "stopped"
    run = python(f"""
        hormodular.load_plugin(PLUGIN)
        hormodular.evolve(TRIPOD, {str(whole)!r}, **{EVOLVE!r})
        class Stop(Exception):
            pass
        def stop_after_two(record):
            if record["generation"] == 2:
                raise Stop()
        try:
            hormodular.evolve(TRIPOD, {str(stopped)!r}, progress=stop_after_two, **{EVOLVE!r})
        except Stop:
            pass
        result = hormodular.evolve(resume={str(stopped)!r})
        print(json.dumps(dict(generations=result["generations"], best=result["best_speed_cm_s"])))
    """)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout.splitlines()[-1])
    assert out["generations"] == 4
    assert (stopped / "best.genotype").read_bytes() == (whole / "best.genotype").read_bytes()
    assert (stopped / "multidof-7-tripod.txt").read_bytes() == (whole / "multidof-7-tripod.txt").read_bytes()
    assert "ID A O Phi S" in (whole / "multidof-7-tripod.txt").read_text()
    cli_folder = tmp_path / "cli"
    args = [BINARY, "--plugin", PLUGIN, "evolve", TRIPOD, "--out", str(cli_folder), "--no-video"]
    for key, value in EVOLVE.items():
        args += ["--" + key.replace("_", "-"), str(value)]
    cli = subprocess.run(args, capture_output=True, text=True)
    assert cli.returncode == 0, cli.stdout + cli.stderr
    assert (cli_folder / "best.genotype").read_bytes() == (whole / "best.genotype").read_bytes()


def test_a_bad_plugin_is_an_error_naming_the_file():
    with pytest.raises(hormodular.Error, match=r"^plugin /no/such/plugin\.so: does not exist$"):
        hormodular.load_plugin("/no/such/plugin.so")
    with pytest.raises(TypeError, match="path must be a path"):
        hormodular.load_plugin(3)
    with pytest.raises(hormodular.Error, match=r"^path: the value is empty$"):
        hormodular.load_plugin("")
    with pytest.raises(TypeError, match="path must be a path"):
        hormodular.load_plugin(float("nan"))
    with pytest.raises(hormodular.Error, match="is not a file"):
        hormodular.load_plugin(SOURCE)
    run = python("", env={"HORMODULAR_PLUGINS": "/no/such.so"})
    assert run.returncode != 0
    assert "HORMODULAR_PLUGINS: plugin /no/such.so: does not exist" in run.stderr
    run = python("hormodular.load_plugin(PLUGIN)", env={"HORMODULAR_TEST_CLASH": "terrain-example"})
    assert run.returncode != 0
    assert 'registering the terrain kind "ridges": its example "ridges:tall" does not parse' in run.stderr
    # Without the plugin its names are unknown, in Python's words.
    with pytest.raises(hormodular.Error, match=r'^gait_model: "square-wave" is not a gait model \(known: '):
        hormodular.simulate(TRIPOD, gaits=GAITS, gait_model="square-wave", time=1)
