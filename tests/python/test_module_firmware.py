# SPDX-License-Identifier: GPL-3.0-or-later
"""The module firmware from Python: program="firmware" and emulate_modules=True."""
import os
import shutil

import pytest

import hormodular
from skips import skip_or_fail

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
TREE = os.path.join(SOURCE, "gaits", "tree")


def test_the_firmware_program_finds_the_cpp_keys():
    cpp = hormodular.discover(TRIPOD, gaits=TREE)
    firmware = hormodular.discover(TRIPOD, gaits=TREE, program="firmware")
    assert [m.key for m in firmware.modules] == [m.key for m in cpp.modules]
    assert firmware.discovery_steps == cpp.discovery_steps


def test_a_module_program_name_that_is_not_one_is_refused():
    with pytest.raises(ValueError, match='program: "java" is not a module program'):
        hormodular.discover(TRIPOD, program="java")


def test_emulated_modules_walk_the_tripod():
    if shutil.which("avr-gcc") is None:
        skip_or_fail("avr-gcc is not installed")
    report = hormodular.simulate(TRIPOD, gaits=TREE, time=5, emulate_modules=True)
    emulated = report.report["emulated"]
    assert emulated["keys_as_cpp"] is True
    assert len(emulated["modules"]) == 7
    assert report.speed_cm_s > 5
    found = hormodular.discover(TRIPOD, gaits=TREE, emulate_modules=True)
    assert found.report["emulated"]["keys_as_cpp"] is True


def test_the_firmware_program_runs_a_rule_file_in_every_module(tmp_path):
    rule = tmp_path / "rule.txt"
    shutil.copy(os.path.join(SOURCE, "gaits", "default-rule.txt"), rule)
    cpp = hormodular.simulate(TRIPOD, gaits=TREE, time=2, gait_model=f"rule:{rule}")
    firmware = hormodular.simulate(TRIPOD, gaits=TREE, time=2, gait_model=f"rule:{rule}", program="firmware")
    assert [m["gait"] for m in firmware.report["modules"]] == ["rule"] * 7
    assert [m["key"] for m in firmware.report["modules"]] == [m["key"] for m in cpp.report["modules"]]
