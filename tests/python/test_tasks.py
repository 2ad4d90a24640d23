# SPDX-License-Identifier: GPL-3.0-or-later
"""Tasks from Python (issue 38): every run's measures whatever the fitness, the fitness measures by
name, and the energy checked against an independent sum over Simulation.state."""
import math
import os

import numpy as np
import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")


def test_the_energy_is_the_sum_of_torque_times_speed_over_the_state_within_one_percent():
    sim = hormodular.Simulation(TRIPOD)
    n = sim.modules
    energy = 0.0
    for k in range(int(round(3.0 / sim.dt))):
        t = k * sim.dt
        sim.set_targets([40 * math.sin(2 * math.pi * t + i * math.pi / 2) for i in range(n)])
        sim.step(1)
        state = sim.state
        energy += float(np.sum(np.abs(state.joint_torques * np.radians(state.joint_velocities)))) * sim.dt
    assert energy > 1.0
    assert state.energy_j == pytest.approx(energy, rel=0.01)
    assert 0.1 < state.mass_kg < 2.0


def test_a_still_robot_spends_almost_no_energy():
    sim = hormodular.Simulation(TRIPOD)
    sim.set_targets([0] * sim.modules)
    sim.step(int(round(5.0 / sim.dt)))
    assert sim.state.energy_j < 0.01
    assert abs(sim.state.turned_deg) < 0.1


def test_every_run_reports_its_measures_whatever_the_fitness():
    plain = hormodular.simulate(TRIPOD, time=4, sample_period=None)
    assert plain.fitness is None
    dx, dy = plain.displacement_m
    assert math.hypot(dx, dy) == pytest.approx(plain.distance_m, rel=1e-9)
    assert plain.heading_deg == pytest.approx(math.degrees(math.atan2(dy, dx)), abs=1e-9)
    assert plain.energy_j > 0
    assert plain.cost_of_transport > 0
    assert plain.yaw_rate_deg_s is not None
    cot = hormodular.simulate(TRIPOD, time=4, sample_period=None, fitness="cost-of-transport")
    assert cot.fitness["score"] == pytest.approx(plain.cost_of_transport, rel=1e-12)
    assert cot.fitness["unit"] == ""
    along = hormodular.simulate(TRIPOD, time=4, sample_period=None, fitness=f"direction:{plain.heading_deg}")
    assert along.fitness["score"] == pytest.approx(plain.speed_cm_s, rel=1e-9)
    assert along.speed_cm_s == plain.speed_cm_s  # the fitness changes nothing of the run


def test_the_registry_lists_the_measures_with_their_units():
    measures = hormodular.fitness_measures()
    assert set(measures) >= {"speed", "direction", "target", "turn", "cost-of-transport"}
    form, help_text, unit, lower = measures["cost-of-transport"]
    assert form == "cost-of-transport" and unit == "" and lower is True
    assert measures["target"][0] == "target:X:Y"
    assert measures["turn"][2] == "°/s"


@pytest.mark.parametrize("spec, message", [
    ("direction:nan", "the heading nan is not a finite number"),
    ("target:1", "is not of the form target:X:Y"),
    ("turn:2", "out of range"),
    ("walk", "is not a fitness measure"),
])
def test_bad_fitness_names_are_errors_naming_the_argument(spec, message):
    with pytest.raises(ValueError, match="fitness") as caught:
        hormodular.simulate(TRIPOD, time=1, sample_period=None, fitness=spec)
    assert message in str(caught.value)


def test_evolve_body_scores_bodies_by_the_fitness_and_refuses_a_lower_is_better_one(tmp_path):
    tables = hormodular.evolve_body(tmp_path / "run", bodies=4, population=2, batch=2, modules=(2, 3),
                                    inner_budget=10, inner_population=5, eval_time=1, seed=2, workers=1,
                                    fitness="turn:0")
    assert len(tables.bodies) == 4
    assert '"fitness": "turn:0"' in (tmp_path / "run" / "run.json").read_text()
    with pytest.raises(hormodular.Error, match="fitness: cost-of-transport is lower-is-better"):
        hormodular.evolve_body(tmp_path / "other", bodies=4, fitness="cost-of-transport")
    assert not (tmp_path / "other").exists()


def test_evolve_minimises_a_cost_of_transport(tmp_path):
    run = hormodular.evolve(TRIPOD, tmp_path / "cot", population=8, generations=2, eval_time=2, seed=4,
                            fitness="cost-of-transport", workers=1)
    log = (tmp_path / "cot" / "log.csv").read_text().splitlines()[1:]
    bests = [float(line.split(",")[2]) for line in log]
    assert run["best_speed_cm_s"] == pytest.approx(bests[-1])  # the cost, not 100 times it
    means = [float(line.split(",")[3]) for line in log]
    assert bests == sorted(bests, reverse=True)  # the best so far only falls
    assert all(b <= m for b, m in zip(bests, means))


def test_evolve_with_objectives_writes_a_front_that_simulate_reproduces(tmp_path):
    result = hormodular.evolve(TRIPOD, tmp_path / "front", objectives=["speed", "cost-of-transport"], population=8,
                               generations=2, eval_time=2, seed=3, workers=1)
    lines = (tmp_path / "front" / "front.csv").read_text().splitlines()
    assert lines[0] == "member,speed,cost-of-transport,gaits"
    member, speed, cost, gaits = lines[1].split(",")
    assert gaits == "front/1" and "front.csv" in result["files"]
    # Sinusoid runs are scored open loop: the member's genotype, walked open loop, scores its row.
    walked = hormodular.simulate(TRIPOD, str(tmp_path / "front" / gaits / "gait.genotype"), time=2,
                                 sample_period=None)
    assert walked.speed_cm_s == pytest.approx(float(speed), rel=1e-9)
    assert walked.cost_of_transport == pytest.approx(float(cost), rel=1e-9)
    same = hormodular.evolve(TRIPOD, tmp_path / "again", objectives="speed,cost-of-transport", population=8,
                             generations=2, eval_time=2, seed=3, workers=2)
    assert (tmp_path / "again" / "front.csv").read_text() == (tmp_path / "front" / "front.csv").read_text()
    assert same["best_speed_cm_s"] == result["best_speed_cm_s"]
    assert result["front"][0]["member"] == 1 and result["front"][0]["speed"] == pytest.approx(float(speed))
    assert result["front"][0]["cost-of-transport"] == pytest.approx(float(cost))
    assert result["front"][0]["gaits"].endswith("front/1") and result["hypervolume"] > 0
    assert result["best_speed_cm_s"] == pytest.approx(float(speed))


@pytest.mark.parametrize("objectives, error, message", [
    ("speed", hormodular.Error, "objectives: one objective is a --fitness"),
    (["speed", 3], TypeError, "objectives must be fitness specs"),
    (5, TypeError, "objectives must be a string of specs or a list"),
    ("speed,speed", hormodular.Error, "objectives: speed is given twice"),
])
def test_bad_objectives_are_errors_naming_the_keyword(tmp_path, objectives, error, message):
    with pytest.raises(error, match=message):
        hormodular.evolve(TRIPOD, tmp_path / "bad", objectives=objectives, population=8, generations=1, eval_time=1)
    assert not (tmp_path / "bad").exists()


def test_simulate_follows_a_route_of_waypoints_given_as_a_list_or_a_file(tmp_path):
    genotype = os.path.join(SOURCE, "gaits", "evolved", "multidof-7-tripod.genotype")
    listed = hormodular.simulate(TRIPOD, genotype, time=4, sample_period=None, waypoints=[(0.2, -0.1), (5, 5)])
    route = tmp_path / "route.txt"
    route.write_text("0.2 -0.1\n5 5\n")
    filed = hormodular.simulate(TRIPOD, genotype, time=4, sample_period=None, waypoints=route)
    assert listed.waypoints == filed.waypoints
    assert listed.waypoints["reached"] == 1 and listed.waypoints["radius_m"] == 0.15
    first, far = listed.waypoints["route"]
    assert 0 < first["reached_s"] < 4 and far["reached_s"] is None
    wide = hormodular.simulate(TRIPOD, genotype, time=4, sample_period=None, waypoints=[(0.2, -0.1)],
                               waypoint_radius=0.3)
    assert wide.waypoints["route"][0]["reached_s"] < first["reached_s"]
    assert hormodular.simulate(TRIPOD, genotype, time=1, sample_period=None).waypoints is None


@pytest.mark.parametrize("waypoints, radius, error, message", [
    ([(0, 0, 0)], 0.15, hormodular.Error, r"waypoints\[0\]: a waypoint is \(x, y\)"),
    ([(float("nan"), 0)], 0.15, hormodular.Error, r"waypoints\[0\] x: nan is not a finite number"),
    ([], 0.15, hormodular.Error, "waypoints: an empty route"),
    ("/no/such/route.txt", 0.15, hormodular.Error, "no such file"),
    (5, 0.15, TypeError, "waypoints must be a route file or a list"),
    ([(0, 0)], 0, hormodular.Error, "waypoint_radius: 0 is out of range"),
    ([(0, 0)], float("nan"), hormodular.Error, "waypoint_radius: nan is not a finite number"),
])
def test_bad_waypoints_are_errors_naming_the_keyword(waypoints, radius, error, message):
    with pytest.raises(error, match=message):
        hormodular.simulate(TRIPOD, time=1, sample_period=None, waypoints=waypoints, waypoint_radius=radius)
