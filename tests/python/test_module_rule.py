# SPDX-License-Identifier: GPL-3.0-or-later
"""A module rule from Python (issue 37): ``gait_model="rule:FILE"`` on simulate, render and
discover; each module's place in its report; bad rule files and specs are errors in Python's names."""
import os

import pytest

import hormodular
from skips import NO_OPENGL, skip_or_fail

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
WAVE = os.path.join(SOURCE, "gaits", "travelling-wave-rule.txt")
SPEC = "rule:" + WAVE
PLACE_KEYS = {"root", "children", "subtree_height", "rest_height", "parent_connector", "own_connector", "rotation",
              "orientation"}


def test_simulate_runs_the_rule_in_every_module():
    report = hormodular.simulate(TRIPOD, gait_model=SPEC, time=2, sample_period=None)
    assert report.gait_model == SPEC
    assert report.protocol == "tree"  # the robot file's thesis gait folder is not read
    assert [m.gait for m in report.modules] == ["rule"] * 7
    assert all(set(m.rule_place) == PLACE_KEYS for m in report.modules)
    assert sum(m.rule_place["root"] for m in report.modules) == 1


def test_the_travelling_wave_rule_walks_a_snake_as_the_default_gait_on_cpg():
    snake = hormodular.snake(6)
    as_rule = hormodular.simulate(snake, gait_model=SPEC, time=4, sample_period=None)
    as_default = hormodular.simulate(snake, gait_model="cpg", time=4, sample_period=None)
    assert [m.gait for m in as_default.modules] == ["default"] * 6
    assert as_rule.distance_m == as_default.distance_m > 0.05


def test_discover_gives_every_module_the_rules_parameters():
    report = hormodular.discover(hormodular.snake(5), gait_model=SPEC)
    by_place = {m.index: m for m in report.modules}
    root = next(m for m in report.modules if m.rule_place["root"])
    assert root.index == 2 and root.parameters[0] == pytest.approx(50) and root.parameters[2] == 0
    # A hop from the root's back (towards module 1) is -60°, from its front +60°.
    assert by_place[1].rule_place["parent_connector"] == "back"
    assert by_place[1].parameters[2] == pytest.approx(300, abs=0.01)
    assert by_place[0].parameters[2] == pytest.approx(240, abs=0.01)
    assert by_place[3].parameters[2] == pytest.approx(60, abs=0.01)
    assert all(m.parameters[3] == pytest.approx(1.5) for m in report.modules)
    # Without a rule there are no parameters, but the places are known.
    plain = hormodular.discover(hormodular.snake(5))
    assert all(m.parameters is None and m.rule_place is not None for m in plain.modules)


def test_render_takes_a_rule(tmp_path):
    out = tmp_path / "strip.png"
    try:
        hormodular.render(TRIPOD, out, gait_model=SPEC, time=1, strip=2, size=(64, 48))
    except hormodular.Error as e:
        if not str(e).startswith(NO_OPENGL):
            raise
        skip_or_fail(str(e))
    assert out.stat().st_size > 500


def bad(tmp_path, text):
    path = tmp_path / "rule.txt"
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize("run", [
    lambda spec: hormodular.simulate(TRIPOD, gait_model=spec, time=1, sample_period=None),
    lambda spec: hormodular.discover(TRIPOD, gait_model=spec),
], ids=["simulate", "discover"])
def test_bad_rules_are_errors_in_pythons_names(tmp_path, run):
    lines = open(WAVE, encoding="utf-8").read().splitlines()
    version_2 = bad(tmp_path, "\n".join("hormodular-rule 2" if line.startswith("hormodular-rule") else line
                                        for line in lines))
    for spec, expected in [
        ("rule:", "gait_model: \"rule:\" names no file"),
        ("rule:" + str(tmp_path), "gait_model rule:" + str(tmp_path) + ": a folder, not a rule file"),
        ("rule:" + str(tmp_path / "none.txt"), "gait_model rule:" + str(tmp_path / "none.txt") + ": no such rule file"),
        ("rule:" + version_2, version_2 + ":"),
        ("rules", "gait_model: \"rules\" is not a gait model"),
    ]:
        with pytest.raises(hormodular.Error) as error:
            run(spec)
        assert expected in str(error.value)
        assert "--" not in str(error.value), str(error.value)
    with pytest.raises(TypeError, match="gait_model"):
        run(3)


def test_a_rule_takes_no_genotype():
    with pytest.raises(hormodular.Error, match="is a module rule, which every module runs on its own place: it takes "
                                                "no genotype"):
        hormodular.evaluate(TRIPOD, [[0.0] * 22], eval_time=1, gait_model=SPEC)
