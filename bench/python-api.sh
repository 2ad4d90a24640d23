#!/usr/bin/env bash
# Python against the C++ loop on the tripod (issue 22), simulated seconds per CPU second, each the
# same gait on the same settings, one run each (best of REPEATS):
#   C++ loop          simulate(genotype): the open-loop sinusoid in the C++ control loop
#   Simulation.step   a Python loop setting the sinusoid's targets (numpy) every control period
#   controller=       the same sinusoid as a numpy callback f(tick, sensors)
#   ModuleProgram     a Python module program in every module: pings every communication period
#                     (local IDs), a sinusoid joint target every control period
# The distances show that the first three run the very same gait.
# usage: bench/python-api.sh [SIM_SECONDS] [REPEATS]
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHONPATH=build/python /usr/bin/python3 - "${1:-20}" "${2:-3}" <<'PY'
import math
import sys
import time
import warnings

import numpy as np
import hormodular

warnings.simplefilter("ignore")  # the thesis gait's clamped joints
seconds, repeats = float(sys.argv[1]), int(sys.argv[2])
robot = hormodular.Robot.from_file("robots/multidof-7-tripod.xml")
genes = np.array([float(x) for line in open("gaits/thesis/multidof-7-tripod.genotype")
                  if line.strip() and not line.startswith("#") for x in line.split()])
amplitude, offset, phase, f = genes[0:-1:3], genes[1:-1:3], genes[2:-1:3], genes[-1]
phase_rad = phase * np.pi / 180


def targets(t):
    return amplitude * np.sin(2 * np.pi * f * t + phase_rad) + offset


def cpp_loop():
    return hormodular.simulate(robot, genes, time=seconds, sample_period=None).distance_m


def stepped():
    sim = hormodular.Simulation(robot)
    dt = sim.dt
    for k in range(round(seconds / dt)):
        sim.set_targets(targets(k * dt))
        sim.step()
    return sim.state.distance


def callback():
    return hormodular.simulate(robot, controller=lambda tick, sensors: targets(tick.time), time=seconds,
                               sample_period=None).distance_m


class Pings(hormodular.ModuleProgram):
    def __init__(self):
        self.local_id = None

    def communicate(self, ports, clock, sensors):
        if clock.step > 0:
            self.local_id = hormodular.local_id_of(ports, sensors.orientation)
        for c in ("front", "right", "back", "left"):
            ports[c].input.clear()
            ports[c].send(hormodular.PingHormone(sensors.orientation), c)

    def joint_target(self, clock, sensors):
        return 0.0 if self.local_id is None else 30 * math.sin(2 * math.pi * clock.time)

    def status(self):
        return None if self.local_id is None else {"local_id": self.local_id, "key": self.local_id}


def program():
    return hormodular.simulate(robot, program=Pings, time=seconds, sample_period=None).distance_m


def rate(run):
    best, distance = 0.0, None
    for _ in range(repeats):
        start = time.process_time()
        distance = run()
        best = max(best, seconds / (time.process_time() - start))
    return best, distance


print(f"tripod, {seconds:g} simulated s at dt 5 ms, best of {repeats}; simulated s per CPU s")
base, base_distance = rate(cpp_loop)
print(f"  {'C++ loop (simulate, genotype)':34s} {base:8.1f}          distance {base_distance:.9f} m")
for name, run, goal in (("Simulation.step from Python", stepped, 0.7), ("controller= numpy callback", callback, 0.5),
                        ("Python ModuleProgram", program, 0.2)):
    r, distance = rate(run)
    print(f"  {name:34s} {r:8.1f}  {r / base:5.2f} x  distance {distance:.9f} m  (goal {goal} x)")
PY
