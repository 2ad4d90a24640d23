# SPDX-License-Identifier: GPL-3.0-or-later
"""The typed Python API (issue 22): robots in code, a simulation you step, your own controller and
module program, the hormone trace, bounds and genotype files."""
import csv
import io
import math
import os
import subprocess

import numpy as np
import pytest

import hormodular
from skips import NO_OPENGL, skip_or_fail

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
TRIPOD_GENOTYPE = os.path.join(SOURCE, "gaits", "thesis", "multidof-7-tripod.genotype")
THESIS_GAITS = os.path.join(SOURCE, "gaits", "thesis")


def genes_of(path):
    rows = [line.split() for line in open(path, encoding="utf-8") if line.strip() and not line.startswith("#")]
    return np.array([float(x) for row in rows for x in row])


def sinusoid(genes):
    """The shipped open-loop gait as targets at time t (what the C++ oscillator computes)."""
    amplitude, offset, phase, f = genes[0:-1:3], genes[1:-1:3], genes[2:-1:3], genes[-1]
    return lambda t: np.clip(amplitude * np.sin(2 * np.pi * f * t + phase * np.pi / 180) + offset, -90, 90)


def test_a_robot_holds_its_description_not_its_path(tmp_path):
    copy = tmp_path / "tripod.xml"
    copy.write_text(open(TRIPOD, encoding="utf-8").read())
    robot = hormodular.Robot.from_file(copy)
    before = hormodular.simulate(robot, TRIPOD_GENOTYPE, time=1, sample_period=None).distance_m
    copy.write_text("<broken")  # editing the file afterwards changes nothing
    assert hormodular.simulate(robot, TRIPOD_GENOTYPE, time=1, sample_period=None).distance_m == before
    again = hormodular.Robot.from_xml(robot.to_xml())
    assert again == robot and hash(again) == hash(robot) and len({robot, again}) == 1
    assert again.path is None and robot.path == str(copy)
    assert repr(robot) == "Robot('MultiDof-7-tripod', 7 modules)"
    with pytest.raises(AttributeError):
        robot.name = "other"
    with pytest.raises(hormodular.Error, match="no-such.xml"):
        hormodular.Robot.from_file(tmp_path / "no-such.xml")
    with pytest.raises(TypeError):
        hormodular.Robot.from_file(3)


def test_robots_built_in_code():
    builder = hormodular.RobotBuilder("L")
    a, b, c = builder.add_module(), builder.add_module(), builder.add_module()
    robot = builder.connect(a, "front", b, hormodular.Connector.BACK).connect(b, "left", c, "back", rotation=1).build()
    assert len(robot) == 3 and robot.name == "L"
    assert [(x.module, x.connector, x.other, x.other_connector) for x in robot.connections] == [
        (0, "front", 1, "back"), (1, "left", 2, "back")]
    # The same robot from a file reads back equal; a snake is front-to-back.
    assert hormodular.Robot.from_xml(robot.to_xml()) == robot
    snake = hormodular.snake(4)
    assert len(snake) == 4 and all(x.connector == "front" and x.other_connector == "back" for x in snake.connections)
    assert hormodular.random_tree(8, seed=3) == hormodular.random_tree(8, seed=3) != hormodular.random_tree(8, seed=4)
    assert hormodular.discover(hormodular.random_tree(8, seed=3)).configuration is not None
    two = hormodular.RobotBuilder()
    two.add_module(), two.add_module()
    with pytest.raises(hormodular.Error, match="\"top\" is not a connector"):
        two.connect(0, "top", 1, "back")
    with pytest.raises(hormodular.Error,
                       match=r"connect: other 5 does not exist: add_module\(\) it first \(the builder has modules 0..1\)"):
        two.connect(0, "front", 5, "back")
    bad = hormodular.RobotBuilder("twice")
    for _ in range(3):
        bad.add_module()
    bad.connect(0, "front", 1, "back").connect(0, "front", 2, "back")
    with pytest.raises(hormodular.Error, match="front"):
        bad.build()
    with pytest.raises(hormodular.Error, match="multiple of 90"):
        hormodular.RobotBuilder().add_module((45, 0, 0))
    with pytest.raises(TypeError):
        hormodular.snake(2.5)
    with pytest.raises(hormodular.Error, match="n: "):
        hormodular.snake(0)


def test_stepping_a_simulation_with_the_sinusoid_equals_the_open_loop_run():
    genes = genes_of(TRIPOD_GENOTYPE)
    targets = sinusoid(genes)
    sim = hormodular.Simulation(TRIPOD)
    steps = round(1.0 / sim.dt)
    for k in range(steps):
        sim.set_targets(targets(k * sim.dt))
        sim.step()
    state = sim.state
    expected = hormodular.simulate(TRIPOD, genes, time=1.0, sample_period=None).distance_m
    assert state.distance == pytest.approx(expected, rel=1e-9)
    assert state.time == pytest.approx(1.0)
    # Not one scalar: the whole trajectory, sample by sample (every 10 ms), is the open-loop run's.
    run = hormodular.simulate(TRIPOD, genes, time=1.0, sample_period=0.01)
    sim.reset()
    centres, angles = [], []
    for k in range(steps):
        if k % 2 == 0:
            centres.append(np.array(sim.state.centre))
            angles.append(sim.state.joint_angles.copy())
        sim.set_targets(targets(k * sim.dt))
        sim.step()
    centres.append(np.array(sim.state.centre))
    angles.append(sim.state.joint_angles.copy())
    assert run.centre.shape == (len(centres), 3) and run.joint_angles.shape == (len(angles), 7)
    assert np.allclose(np.array(centres), run.centre, rtol=0, atol=1e-9)
    assert np.allclose(np.array(angles), run.joint_angles, rtol=0, atol=1e-6)
    assert np.ptp(run.joint_angles, axis=0).min() > 1  # every joint moved: the comparison means something
    assert state.joint_angles.shape == (7,) and state.module_poses.shape == (7, 7)
    assert state.gravity.shape == (7, 3) and state.angular_rate.shape == (7, 3)
    assert np.allclose(np.linalg.norm(state.gravity, axis=1), 1)
    assert np.allclose(np.linalg.norm(state.module_poses[:, 3:], axis=1), 1)
    assert np.any(state.joint_torques != 0) and np.any(state.joint_velocities != 0)
    sim.reset()
    assert sim.time == 0 and sim.state.distance == 0
    with pytest.raises(ValueError, match=r"expected 7 joint targets.*\(3,\)"):
        sim.set_targets([0, 0, 0])
    with pytest.raises(hormodular.Error, match="module 2's target is nan"):
        sim.set_targets([0, 0, float("nan"), 0, 0, 0, 0])
    with pytest.raises(hormodular.Error, match="n: "):
        sim.step(0)


def test_a_python_controller_computing_the_sinusoid_equals_simulate_open_loop():
    genes = genes_of(TRIPOD_GENOTYPE)
    targets = sinusoid(genes)
    seen = []

    def controller(tick, sensors):
        if tick.step == 0:
            seen.append((tick.dt, sensors.joint_angles.shape, sensors.gravity.shape))
        return targets(tick.time)

    mine = hormodular.simulate(TRIPOD, controller=controller, time=3, sample_period=None)
    cli = subprocess.run([BINARY, "simulate", TRIPOD, "--open-loop", "--params", TRIPOD_GENOTYPE, "--time", "3",
                          "--json"], capture_output=True, text=True, check=True)
    expected = __import__("json").loads(cli.stdout)["distance_m"]
    assert mine.distance_m == pytest.approx(expected, rel=1e-9)
    assert mine.controller == "own" and seen == [(0.005, (7,), (7, 3))]


def test_what_a_controller_does_wrong_is_an_error_naming_it():
    with pytest.raises(ValueError, match="expected 7 joint targets"):
        hormodular.simulate(TRIPOD, controller=lambda tick, sensors: [0, 0], time=0.1)
    with pytest.raises(ZeroDivisionError):
        hormodular.simulate(TRIPOD, controller=lambda tick, sensors: 1 / 0, time=0.1)
    with pytest.raises(TypeError, match="controller must be a function"):
        hormodular.simulate(TRIPOD, controller=3, time=0.1)
    with pytest.raises(hormodular.Error, match="not both"):
        hormodular.simulate(TRIPOD, TRIPOD_GENOTYPE, controller=lambda t, s: np.zeros(7), time=0.1)
    with pytest.raises(hormodular.Error, match="^loss, duplicate"):
        hormodular.simulate(TRIPOD, controller=lambda t, s: np.zeros(7), time=0.1, loss=0.5)


class PingsAndIds(hormodular.ModuleProgram):
    """A protocol's first step, in Python: ping every connector, work out the local ID."""

    def __init__(self):
        self.local_id = None

    def communicate(self, ports, clock, sensors):
        if clock.step > 0:
            self.local_id = hormodular.local_id_of(ports, sensors.orientation)
        for connector in hormodular.Connector.__members__.values():
            ports[connector].input.clear()
            ports[connector].output.append(hormodular.Hormone(connector, hormodular.PingHormone(sensors.orientation)))

    def joint_target(self, clock, sensors):
        return 20 * math.sin(2 * math.pi * clock.time) if self.local_id is not None else 0.0

    def status(self):
        return None if self.local_id is None else {"local_id": self.local_id, "key": self.local_id, "role": "leg"}


def test_a_module_program_in_python_discovers_the_robot():
    robot = hormodular.Robot.from_file(TRIPOD)
    found = hormodular.discover(robot, program=PingsAndIds)
    assert [m.local_id for m in found.modules] == robot.local_ids
    assert all(m.role is hormodular.Role.LEG and m.discovered_step == 1 for m in found.modules)
    run = hormodular.simulate(robot, program=PingsAndIds, time=1, trace=True)
    assert [m.local_id for m in run.modules] == robot.local_ids
    assert len(run.hormones) == 10 * 2 * len(robot.connections)  # 10 steps, a ping each way per connection
    assert set(run.hormones["type"]) == {"ping"}
    assert abs(run.joint_angles[-1]).max() > 5  # they move once they know who they are
    with pytest.raises(hormodular.Error, match="threads"):
        hormodular.discover(robot, program=PingsAndIds, threads=True)
    with pytest.raises(TypeError, match="ModuleProgram class"):
        hormodular.discover(robot, program=PingsAndIds())


def test_ports_a_program_keeps_stay_valid_objects():
    class Keeper(hormodular.ModuleProgram):
        kept = []

        def communicate(self, ports, clock, sensors):
            Keeper.kept.append(ports)
            ports["front"].send(hormodular.LegHormone(), "front")

    hormodular.discover(hormodular.snake(2), program=Keeper)
    assert len(Keeper.kept) > 2
    # A copy of a step gone by, never the transport's buffers: reading it after the run is safe.
    assert [h.type for h in Keeper.kept[0]["front"].output] == ["leg"]
    assert len(Keeper.kept[0]) == 4


def test_custom_hormones_carry_bytes_between_python_programs():
    class Counter(hormodular.ModuleProgram):
        def __init__(self):
            self.heard = 0

        def communicate(self, ports, clock, sensors):
            for c in ("front", "right", "back", "left"):
                for h in ports[c].input:
                    assert isinstance(h.payload, hormodular.CustomHormone) and h.payload.data == b"\x07hi"
                    self.heard += 1
                ports[c].input.clear()
                ports[c].send(hormodular.CustomHormone(200, b"\x07hi"), c)

        def status(self):
            return {"key": self.heard}

    run = hormodular.discover(hormodular.snake(3), program=Counter)
    assert [m.key for m in run.modules][0] > 0
    with pytest.raises(ValueError, match="16 bytes"):
        hormodular.CustomHormone(1, bytes(17))
    with pytest.raises(ValueError, match="not a connector"):
        hormodular.Hormone("top", hormodular.LegHormone())


def test_the_hormone_trace_is_the_clis(tmp_path):
    run = hormodular.simulate(TRIPOD, gaits=THESIS_GAITS, time=0.5, trace=True, sample_period=None)
    out = tmp_path / "trace.csv"
    subprocess.run([BINARY, "simulate", TRIPOD, "--gaits", THESIS_GAITS, "--time", "0.5", "--trace-hormones",
                    str(out)], capture_output=True, check=True)
    rows = list(csv.reader(io.StringIO(out.read_text())))
    assert rows[0] == list(hormodular.HORMONE_DTYPE.names)
    assert run.hormones.dtype == hormodular.HORMONE_DTYPE and len(run.hormones) == len(rows) - 1 > 50
    assert [tuple(str(v) for v in r) for r in run.hormones.tolist()] == [tuple(r) for r in rows[1:]]


def test_bounds_and_genotype_files(tmp_path):
    lower, upper = hormodular.default_bounds(TRIPOD)
    assert lower.shape == upper.shape == (22,) and np.all(lower < upper)
    assert list(upper[:3]) == [60, 15, 360] and upper[-1] == 1.5
    genes = genes_of(TRIPOD_GENOTYPE)
    path = tmp_path / "g.genotype"
    hormodular.save_genotype(path, genes)
    assert np.array_equal(genes_of(path), genes)
    assert (hormodular.simulate(TRIPOD, path, time=1, sample_period=None).distance_m ==
            hormodular.simulate(TRIPOD, genes, time=1, sample_period=None).distance_m)
    with pytest.raises(hormodular.Error, match="force=True"):
        hormodular.save_genotype(path, genes)
    hormodular.save_genotype(path, genes * 0.5, force=True)
    assert np.allclose(genes_of(path), genes * 0.5)
    with pytest.raises(hormodular.Error, match="3 × modules \\+ 1"):
        hormodular.save_genotype(tmp_path / "short", genes[:5])
    assert not (tmp_path / "short").exists()


def test_evaluate_keeps_the_compiled_model_and_the_numbers():
    genes = genes_of(TRIPOD_GENOTYPE)
    robot = hormodular.Robot.from_file(TRIPOD)
    first = hormodular.evaluate(robot, genes, eval_time=1)
    assert np.array_equal(hormodular.evaluate(robot, genes, eval_time=1), first)
    other = hormodular.evaluate(robot, genes, eval_time=1, settings=hormodular.Settings(friction=0.5))
    assert other[0] != first[0]


def test_a_frame_rendered_from_python():
    sim = hormodular.Simulation(hormodular.snake(3))
    try:
        frame = sim.render(64, 48)
    except hormodular.Error as e:
        if not str(e).startswith(NO_OPENGL):
            raise  # a real error of the renderer is a failure
        skip_or_fail(str(e))
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert frame.std() > 5  # a scene, not a blank frame
    # Another size, another renderer, then back: each makes and frees its own OpenGL context in
    # this one process, and the frame comes out the same.
    assert sim.render(80, 60).shape == (60, 80, 3)
    assert np.array_equal(sim.render(64, 48), frame)
    assert np.array_equal(hormodular.Simulation(hormodular.snake(3)).render(64, 48), frame)


def test_every_public_name_is_documented():  # and typed: tests/python/test_stub.py
    for name in hormodular.__all__:
        if name.startswith("__") or name == "HORMONE_DTYPE":
            continue
        thing = getattr(hormodular, name)
        assert (thing.__doc__ or "").strip(), f"{name} has no docstring"


def test_terrains_are_a_keyword_of_the_runs_and_refused_when_bad(tmp_path):
    flat = hormodular.simulate(TRIPOD, time=2, sample_period=None)
    assert flat.terrain == "flat"
    uphill = hormodular.simulate(TRIPOD, time=2, sample_period=None, terrain="slope:10")
    assert uphill.terrain == "slope:10" and uphill.climb_m > 0
    # The same terrain through the Simulation and evaluate: the ground is in the model.
    assert 'type="hfield"' in hormodular.Robot.from_file(TRIPOD).to_mjcf(terrain="rough:0.02:0.25:3")
    genes = np.zeros((1, 22))
    genes[0, -1] = 1.0
    assert hormodular.evaluate(TRIPOD, genes, eval_time=1, terrain="slope:20") != \
        hormodular.evaluate(TRIPOD, genes, eval_time=1)
    with pytest.raises(hormodular.Error, match="terrain: the slope 95 is out of range"):
        hormodular.simulate(TRIPOD, time=1, terrain="slope:95")
    with pytest.raises(TypeError, match="terrain must be a terrain spec"):
        hormodular.simulate(TRIPOD, time=1, terrain=10)
    with pytest.raises(hormodular.Error, match="terrain_seeds: draws grounds of a rough terrain"):
        hormodular.evolve(TRIPOD, tmp_path / "run", population=6, generations=1, eval_time=1, terrain="flat",
                          terrain_seeds=2)
    assert not (tmp_path / "run").exists()
    with pytest.raises(hormodular.Error, match="aggregate: one terrain has one speed"):
        hormodular.evolve(TRIPOD, tmp_path / "one", population=6, generations=1, eval_time=1, aggregate="min")
    assert not (tmp_path / "one").exists()
    run = hormodular.evolve(TRIPOD, tmp_path / "set", population=6, generations=1, eval_time=1,
                            terrain=["flat", "rough:0.02:0.25"], terrain_seeds=2, aggregate="min")
    recorded = __import__("json").loads((tmp_path / "set" / "run.json").read_text())
    assert recorded["terrains"] == ["flat", "rough:0.02:0.25:1", "rough:0.02:0.25:2"]
    assert recorded["aggregate"] == "min"
    assert run is not None
