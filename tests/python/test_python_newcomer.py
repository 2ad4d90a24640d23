# SPDX-License-Identifier: GPL-3.0-or-later
"""Python as a new user tries it (issue 39): objects kept past their call, numpy's numbers, robots
that cannot be bolted together, and reports that agree with each other."""
import operator
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import hormodular
from skips import NO_OPENGL, skip_or_fail

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
TRIPOD_GENOTYPE = os.path.join(SOURCE, "gaits", "thesis", "multidof-7-tripod.genotype")


def run_alone(code):
    """Runs `code` in a Python of its own: a crash there is a failed test here, not a dead pytest."""
    run = subprocess.run([sys.executable, "-c", textwrap.dedent(code), TRIPOD], capture_output=True, text=True,
                         cwd=SOURCE, env=dict(os.environ, PYTHONFAULTHANDLER="1"))
    assert run.returncode == 0, f"exit {run.returncode} (a negative one is a signal: -11 is SIGSEGV)\n{run.stderr}"
    return run.stdout


def test_sensors_and_ticks_a_controller_keeps_stay_valid_after_the_run():
    out = run_alone("""
        import sys
        import numpy as np
        import hormodular
        kept = []
        def controller(tick, sensors):
            kept.append((tick, sensors, sensors.joint_angles.copy(), sensors.gravity.copy()))
            return np.zeros(7)
        hormodular.simulate(sys.argv[1], controller=controller, time=0.2, sample_period=None)
        tick, sensors, angles, gravity = kept[-1]
        # The same object every call, refreshed in place: after the run it holds the last values.
        assert all(k[1] is sensors for k in kept)
        assert np.array_equal(sensors.joint_angles, angles) and np.array_equal(sensors.gravity, gravity)
        assert sensors.joint_velocities.shape == (7,) and sensors.angular_rate.shape == (7, 3)
        assert tick.step == len(kept) - 1 and kept[0][0].step == 0
        del kept[:-1]
        import gc; gc.collect()
        print("ok", float(np.linalg.norm(sensors.gravity[0])))
        """)
    assert out.startswith("ok 1.0")


def test_ports_and_hormones_a_program_keeps_stay_valid_after_the_run():
    out = run_alone("""
        import hormodular
        kept = []
        class Keeper(hormodular.ModuleProgram):
            def communicate(self, ports, clock, sensors):
                port = ports["back"]  # module 1's back holds module 0's front
                heard = list(port.input)
                if len(port.input):
                    kept.append((ports, port, port.input, port.input[0], heard, clock, sensors))
                port.input.clear()
                for _ in range(50):  # the lists grow: their storage moves
                    ports["front"].send(hormodular.LegHormone(), "front")
        hormodular.discover(hormodular.snake(2), program=Keeper)
        ports, port, received, first, heard, clock, sensors = kept[0]
        assert first.type == "leg" and first.source == hormodular.Connector.FRONT
        assert all(h.type == "leg" for h in heard) and len(heard) == 50 and len(received) == 0
        assert len(ports["front"].output) == 50 and len(ports) == 4 and clock.step >= 1
        assert sensors.orientation == (0, 0, 0)
        print("ok")
        """)
    assert out == "ok\n"


def test_hormones_read_from_a_list_are_copies_not_views():
    hormones = hormodular.HormoneList()
    hormones.append(hormodular.Hormone("front", hormodular.PingHormone((90, 0, 0))))
    first = hormones[0]
    (also_first,) = list(hormones)
    hormones.clear()
    hormones.append(hormodular.Hormone("back", hormodular.LegHormone()))
    for _ in range(100):
        hormones.append(hormodular.Hormone("left", hormodular.LegHormone()))
    # A view would now read the "back" hormone (or freed memory).
    for h in (first, also_first):
        assert h.source == hormodular.Connector.FRONT and h.payload.sender_orientation == (90, 0, 0)
    assert hormones[-1].source == hormodular.Connector.LEFT and len(hormones) == 101
    with pytest.raises(IndexError):
        hormones[101]
    seen = []
    for h in hormones:  # appending while iterating goes over what was there
        if len(seen) < 3:
            hormones.append(h)
        seen.append(h)
    assert len(seen) == 101 and len(hormones) == 104


class Three:
    def __index__(self):
        return 3


def test_numpy_numbers_are_taken_where_python_numbers_are():
    sim = hormodular.Simulation(hormodular.snake(3))
    for n in (np.int64(3), np.int32(3), np.uint8(3), Three()):
        before = sim._stepper.steps
        sim.step(n)
        assert sim._stepper.steps == before + 3
    sim.set_targets(np.array([10, 0, -10], dtype=np.float32))
    assert hormodular.snake(np.int16(4)) == hormodular.snake(4)
    assert hormodular.random_tree(np.int64(6), seed=np.uint64(2)) == hormodular.random_tree(6, seed=2)
    builder = hormodular.RobotBuilder("numpy")
    a, b = builder.add_module((np.int64(0), 0, np.int32(90))), builder.add_module()
    assert len(builder.connect(np.int64(a), "front", np.int8(b), "back", rotation=np.int64(0)).build()) == 2
    base = hormodular.simulate(TRIPOD, TRIPOD_GENOTYPE, time=0.5, sample_period=None,
                               settings=hormodular.Settings(friction=0.5, solver_iterations=40))
    mixed = hormodular.simulate(TRIPOD, TRIPOD_GENOTYPE, time=np.float32(0.5), sample_period=None, seed=np.int64(1),
                                settings=hormodular.Settings(friction=np.float32(0.5), solver_iterations=np.int64(40)))
    assert mixed.distance_m == base.distance_m and mixed.sim_time_s == base.sim_time_s
    batch = np.array([[float(x) for line in open(TRIPOD_GENOTYPE) if line.strip() and not line.startswith("#")
                       for x in line.split()]])
    assert np.array_equal(hormodular.evaluate(TRIPOD, batch, eval_time=np.int64(1), workers=np.int64(1)),
                          hormodular.evaluate(TRIPOD, batch, eval_time=1, workers=1))


@pytest.mark.parametrize("value", [True, np.True_, 3.0, np.float64(3), "3", None, 2.5, np.array([3]), 3j])
def test_what_is_no_whole_number_is_a_type_error(value):
    sim = hormodular.Simulation(hormodular.snake(2))
    with pytest.raises(TypeError, match="n must be a whole number"):
        sim.step(value)
    with pytest.raises(TypeError):
        hormodular.snake(value)
    with pytest.raises(TypeError, match="module must be a whole number"):
        hormodular.RobotBuilder().connect(value, "front", 0, "back")


def test_numpy_values_keep_the_rules_of_their_keys():
    sim = hormodular.Simulation(hormodular.snake(2))
    with pytest.raises(hormodular.Error, match="n: "):
        sim.step(np.int64(0))
    for name, value in (("time", np.float64("nan")), ("time", np.float32(-1)), ("seed", np.float64(0.5)),
                        ("loss", np.float32(2))):
        with pytest.raises(hormodular.Error, match=f"^{name}: "):
            hormodular.simulate(TRIPOD, **dict(dict(time=1), **{name: value}))
    for name, value in (("time", np.True_), ("random_phase", np.int64(1))):
        with pytest.raises(TypeError, match=f"{name} must be"):
            hormodular.simulate(TRIPOD, **dict(dict(time=1), **{name: value}))
    with pytest.raises(TypeError, match="Settings.friction must be a number"):
        hormodular.Settings(friction=np.True_)
    with pytest.raises(TypeError, match="Settings.solver_iterations must be a whole number"):
        hormodular.Settings(solver_iterations=np.float64(40))
    with pytest.raises(hormodular.Error, match="friction"):
        hormodular.Settings(friction=np.float64("nan"))
    with pytest.raises(TypeError, match="eval_time must be a number"):
        hormodular.evaluate(TRIPOD, np.zeros(22), eval_time=np.True_)
    # An array of numbers is no number, even of one (numpy's own words are not ours).
    for value in (np.array([0.5]), np.array([1.0, 2.0]), np.array([])):
        with pytest.raises(TypeError, match=r"^time must be a number, not array\("):
            hormodular.simulate(TRIPOD, time=value)
        with pytest.raises(TypeError, match="Settings.friction must be a number"):
            hormodular.Settings(friction=value)
    assert hormodular.simulate(TRIPOD, time=np.array(0.1), sample_period=None).sim_time_s == 0.1  # a 0-d array is
    with pytest.raises(hormodular.Error, match="friction inf is out of range"):  # not pybind11's cast error
        hormodular.Settings(friction=10**400)
    assert operator.index(Three()) == 3


def curled(n):
    builder = hormodular.RobotBuilder("curl")
    modules = [builder.add_module() for _ in range(n)]
    for a, b in zip(modules, modules[1:]):
        builder.connect(a, "right", b, "back")
    return builder


def test_the_builder_refuses_modules_that_overlap_and_names_them(tmp_path):
    assert len(curled(4).build()) == 4  # a square of four touches at faces
    with pytest.raises(hormodular.Error, match=r"^RobotBuilder\('curl'\): modules 0 and 4 overlap at rest"):
        curled(6).build()
    # The same robot as a file: refused naming the file and module 4's line, by every reader.
    def module(i):
        right = f'<right connectedTo="{i + 1}" connector="back" orientation="0"/>' if i < 5 else ""
        back = f'<back connectedTo="{i - 1}" connector="right"/>' if i > 0 else ""
        return f"  <Module>\n    <Joint>{i}</Joint>\n    <Connections>{right}{back}</Connections>\n  </Module>\n"

    xml = '<ModularRobot name="curl">\n' + "".join(module(i) for i in range(6)) + "</ModularRobot>\n"
    path = tmp_path / "curl.xml"
    path.write_text(xml)
    with pytest.raises(hormodular.Error, match=r"curl.xml:\d+: modules 0 and 4 overlap at rest"):
        hormodular.Robot.from_file(path)
    with pytest.raises(hormodular.Error, match="modules 0 and 4 overlap at rest"):
        hormodular.Robot.from_xml(xml)
    binary = os.environ.get("HORMODULAR_BINARY", os.path.join(SOURCE, "build", "hormodular"))
    for command in (["inspect", str(path)], ["simulate", str(path), "--time", "1"], ["discover", str(path)],
                    ["export-mjcf", str(path), "-o", str(tmp_path / "curl.mjcf")],
                    ["evolve", str(path), "--out", str(tmp_path / "run"), "--population", "6", "--generations", "1"]):
        cli = subprocess.run([binary, *command], capture_output=True, text=True)
        assert cli.returncode != 0, command
        assert f"{path}:18: modules 0 and 4 overlap at rest" in cli.stderr, (command, cli.stderr)  # module 4's line
    assert sorted(os.listdir(tmp_path)) == ["curl.xml"]  # nothing written


class Pings(hormodular.ModuleProgram):
    """The guide's program: pings, then the local ID as its key."""

    def __init__(self):
        self.local_id = None

    def communicate(self, ports, clock, sensors):
        if clock.step > 0:
            self.local_id = hormodular.local_id_of(ports, sensors.orientation)
        for connector in ("front", "right", "back", "left"):
            ports[connector].input.clear()
            ports[connector].send(hormodular.PingHormone(sensors.orientation), connector)

    def joint_target(self, clock, sensors):
        return 0.0

    def status(self):
        return None if self.local_id is None else {"local_id": self.local_id, "key": self.local_id}


def test_simulate_and_discover_report_a_program_of_your_own_alike():
    # The tripod's file names a thesis gait folder: a program of your own takes neither its tables
    # nor its protocol, in simulate as in discover.
    found = hormodular.discover(TRIPOD, program=Pings)
    run = hormodular.simulate(TRIPOD, program=Pings, time=1, sample_period=None)
    for key in ("robot", "protocol", "configuration", "discovery_steps", "max_payload_bytes"):
        assert run.report[key] == found.report[key], key
    fields = ("index", "local_id", "role", "key", "discovered_step")
    assert [{k: m[k] for k in fields} for m in run.report["modules"]] == found.report["modules"]
    assert all(m.discovered_step == 1 for m in run.modules)
    # What it says is about your program, not the thesis protocol's Leg hormones or a held-still robot.
    assert "Leg hormones" not in run.report["message"] and "held still" not in run.report["message"]
    assert "status()" in run.report["message"]


def test_a_strip_of_the_default_gait_and_what_a_strip_cannot_show(tmp_path):
    try:
        strip = hormodular.render(hormodular.snake(3), tmp_path / "snake.png", strip=2, size=(64, 48), time=1)
    except hormodular.Error as e:
        if not str(e).startswith(NO_OPENGL):
            raise
        skip_or_fail(str(e))
    assert strip.frames == 2 and (tmp_path / "snake.png").stat().st_size > 0
    with pytest.raises(hormodular.Error, match="no gait of a known frequency runs here"):
        hormodular.render(hormodular.snake(3), tmp_path / "own.png", controller=lambda tick, sensors: np.zeros(3),
                          strip=2, size=(64, 48), time=1)
    assert not (tmp_path / "own.png").exists()


def test_evolve_says_what_it_left_in_its_folder(tmp_path):
    result = hormodular.evolve(TRIPOD, tmp_path / "run", population=6, generations=1, eval_time=0.5)
    assert "log.csv" in result["files"] and "best.genotype" in result["files"]
    for name in result["files"]:
        assert (tmp_path / "run" / name).is_file(), name
    # Nothing else is there but what a resume reads (and the folder's lock file, if it stays).
    unlisted = set(os.listdir(tmp_path / "run")) - set(result["files"]) - {".hormodular.lock"}
    assert unlisted == {"run.json", "robot.xml", "settings.json"}


def test_the_builders_errors_name_the_modules_and_no_lines():
    def built(connections, modules=3):
        builder = hormodular.RobotBuilder("b")
        for _ in range(modules):
            builder.add_module()
        for c in connections:
            builder.connect(*c)
        with pytest.raises(hormodular.Error) as refused:
            builder.build()
        assert "line" not in str(refused.value)  # a robot made in code has no lines
        return str(refused.value)

    assert built([(0, "front", 1, "back"), (0, "front", 2, "back")]) == \
        "RobotBuilder('b'): two modules on one connector: module 0's front connector is already used (by module 1)"
    assert built([(0, "front", 1, "back"), (2, "front", 1, "back")]) == \
        "RobotBuilder('b'): two modules on one connector: module 1's back connector is already used (by module 0)"
    assert "cannot be reached from module 0" in built([(0, "front", 1, "back")])
    assert "closes a loop" in built([(0, "front", 1, "back"), (1, "front", 2, "back"), (2, "front", 0, "back")])
    with pytest.raises(hormodular.Error, match=r"^connect: module 0 does not exist: add_module\(\) it first"):
        hormodular.RobotBuilder().connect(0, "front", 1, "back")
    lone = hormodular.RobotBuilder()
    lone.add_module()
    with pytest.raises(hormodular.Error, match="^connect: module 0 cannot be bolted to itself"):
        lone.connect(0, "front", 0, "back")


def test_every_array_handed_out_owns_its_memory():
    """No view into C++ memory: each array outlives what made it, and changing one changes nothing."""
    sim = hormodular.Simulation(hormodular.snake(3))
    sim.set_targets([10, 20, 30])
    sim.step(5)
    state, targets = sim.state, sim.targets
    lower, upper = hormodular.default_bounds(TRIPOD)
    run = hormodular.simulate(TRIPOD, TRIPOD_GENOTYPE, time=0.2, sample_period=0.05)
    speeds = hormodular.evaluate(TRIPOD, np.vstack([upper]), eval_time=0.2)
    arrays = [state.joint_angles, state.joint_velocities, state.joint_torques, state.module_poses, state.gravity,
              state.angular_rate, targets, lower, upper, run.time, run.centre, run.joint_angles, speeds]
    for a in arrays:
        assert a.base is None and a.flags.owndata, a
    targets[:] = 0
    assert list(sim.targets) == [10, 20, 30]
    del sim
    import gc
    gc.collect()
    assert state.joint_angles.shape == (3,) and np.isfinite(state.module_poses).all()


def test_advice_for_a_robot_without_gait_tables_is_in_python(tmp_path):
    curl = curled(4).build()
    run = hormodular.simulate(curl, time=0.5, sample_period=None)
    message = run.report["message"]
    assert "has no gait table" in message and "default_gait=False" in message and "gaits=DIR" in message
    assert "--" not in message  # no CLI flags for a Python user
    assert "write robot.to_xml() to FILE first" in message  # a robot made in code has no file to evolve
    path = tmp_path / "curl.xml"
    path.write_text(curl.to_xml())
    message = hormodular.simulate(path, time=0.5, sample_period=None).report["message"]
    assert f'hormodular.evolve("{path}", DIR)' in message and "to_xml" not in message


def test_what_status_returns_is_read_with_numpys_numbers_or_refused_in_our_words():
    class Numpy(hormodular.ModuleProgram):
        def status(self):
            return {"local_id": np.int64(5), "key": np.uint64(7), "configuration": np.uint64(9), "is_head": np.True_}

    found = hormodular.discover(hormodular.snake(2), program=Numpy)
    run = hormodular.simulate(hormodular.snake(2), program=Numpy, time=0.2, sample_period=None)
    assert [(m.local_id, m.key, m.discovered_step) for m in found.modules] == [(5, 7, 0)] * 2
    assert [(m.local_id, m.key, m.discovered_step) for m in run.modules] == [(5, 7, 0)] * 2
    for given, error, message in (([1], TypeError, r"status\(\) must return a dict"),
                                   ({"local_id": "x"}, TypeError, r"\"local_id\" must be a whole number, not 'x'"),
                                   ({"key": 2.5}, TypeError, r"\"key\" must be a whole number, not 2.5"),
                                   ({"key": -1}, hormodular.Error, r"\"key\" is -1: expected a whole number in \[0, "),
                                   ({"local_id": 83521}, hormodular.Error, r"\"local_id\" is 83521"),
                                   ({"is_head": 1}, TypeError, r"\"is_head\" must be True or False")):
        class Bad(hormodular.ModuleProgram):
            def status(self, given=given):
                return given

        with pytest.raises(error, match=message):
            hormodular.discover(hormodular.snake(2), program=Bad)


def test_genes_that_are_not_numbers_are_our_type_error_naming_the_argument(tmp_path):
    robot = os.path.join(SOURCE, "robots", "kusanagi-2.xml")
    for call, name in [(lambda: hormodular.evaluate(robot, "abc"), "genotypes"),
                       (lambda: hormodular.evaluate(robot, [[1, "x", 3]]), "genotypes"),
                       (lambda: hormodular.simulate(robot, ["a"] * 7, time=0.1), "genotype"),
                       (lambda: hormodular.save_genotype(tmp_path / "g.genotype", {"a": 1}), "genotype")]:
        with pytest.raises(TypeError, match=f"^{name} must be numbers") as caught:
            call()
        assert "could not convert" not in str(caught.value)


def test_robots_made_in_code_have_the_clis_module_limit():
    # generate-robot --tree/--snake take 1..250 (MuJoCo 2.2.2's limit); so do snake() and random_tree().
    assert len(hormodular.snake(250).modules) == 250
    for make in (hormodular.snake, lambda n: hormodular.random_tree(n, seed=1)):
        with pytest.raises(hormodular.Error, match=r"^n: 251 is out of range"):
            make(251)
