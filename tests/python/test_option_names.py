# SPDX-License-Identifier: GPL-3.0-or-later
"""The application layer's errors name options as the caller spells them: Python reads
``comm_period`` and ``gaits=DIR``, never ``--comm-period`` (tests/cli/hostile_input_test.cpp
holds the CLI to its flags for the same errors)."""
import os

import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
GENOTYPE = os.path.join(SOURCE, "gaits", "thesis", "multidof-7-tripod.genotype")
TREE = os.path.join(SOURCE, "gaits", "tree")
THESIS = os.path.join(SOURCE, "gaits", "thesis")
LOSES_TAIL = os.path.join(SOURCE, "scenarios", "tripod-loses-tail.txt")

CASES = [
    (lambda: hormodular.simulate(TRIPOD, frequency=1.0, time=1),
     "frequency applies to a genotype (genotype=FILE or an array)"),
    (lambda: hormodular.simulate(TRIPOD, GENOTYPE, gait_model="cpg", time=1),
     "gait_model and default_gait=False apply to the hormone controller, not to a genotype"),
    (lambda: hormodular.simulate(TRIPOD, GENOTYPE, scenario=LOSES_TAIL, time=12),
     "scenario applies to the hormone controller, not to a genotype"),
    (lambda: hormodular.simulate(TRIPOD, gaits=THESIS, scenario=LOSES_TAIL, time=12),
     "scenario: the thesis protocol does not follow a robot that changes (protocol=\"tree\", or a tree gait folder)"),
    (lambda: hormodular.simulate(TRIPOD, protocol="thesis", gaits=THESIS, loss=0.1, time=1),
     "the concurrent transport (loss, duplicate, latency_ms, drift_ppm, random_phase, clock events): the thesis "
     "protocol does not run on it (protocol=\"tree\")"),
    (lambda: hormodular.simulate(TRIPOD, gaits=TREE, threads=True, loss=0.1, time=1),
     "threads runs the lock-step protocol on threads: it does not combine with loss, duplicate, latency_ms, "
     "drift_ppm, random_phase or clock events"),
    (lambda: hormodular.simulate(TRIPOD, gaits=TREE, gait_model="walk", time=1), "gait_model: \"walk\" is not a gait model"),
    (lambda: hormodular.simulate(TRIPOD, gaits=TREE, emulate_modules=True, comm_period=0.2, time=1),
     "emulate_modules: the module firmware communicates every 100 ms (every fifth servo frame), so comm_period 0.2 "
     "does not apply"),
    (lambda: hormodular.simulate(TRIPOD, gaits=TREE, emulate_modules=True, imu_noise=2, time=1),
     "emulate_modules: imu_noise does not apply"),
    (lambda: hormodular.discover(TRIPOD, emulate_modules=True, loss=0.1, gaits=TREE),
     "emulate_modules: the links are the modules' own UART wires, so loss, duplicate, latency_ms and random_phase do "
     "not apply (drift_ppm sets each module's resonator error)"),
    (lambda: hormodular.render(TRIPOD, "/no/such/folder/walk.mp4", size=(161, 120), time=1),
     "size 161x120: an .mp4 (H.264) needs an even width and height, e.g. 162x120"),
    (lambda: hormodular.discover(TRIPOD, protocol="thesis", loss=0.1),
     "the concurrent transport (loss, duplicate, latency_ms, drift_ppm, random_phase) needs the tree protocol"),
]


@pytest.mark.parametrize("call, expected", CASES, ids=[expected.split(" ")[0] + str(i) for i, (_, expected) in
                                                       enumerate(CASES)])
def test_app_layer_errors_name_the_keyword(call, expected):
    with pytest.raises(hormodular.Error) as error:
        call()
    message = str(error.value)
    assert expected in message
    assert "--" not in message, message
