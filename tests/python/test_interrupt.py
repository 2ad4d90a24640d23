# SPDX-License-Identifier: GPL-3.0-or-later
"""Ctrl-C during a long batch: evaluate() raises KeyboardInterrupt between evaluations, not after
the whole batch (issue 23)."""
import os
import signal
import subprocess
import sys
import textwrap

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
TRIPOD_GENOTYPE = os.path.join(SOURCE, "gaits", "thesis", "multidof-7-tripod.genotype")

# 2000 evaluations of 30 simulated seconds each: minutes of work on one worker, so a child that
# only honours SIGINT at the end of the batch is still busy when the parent gives up on it.
CHILD = textwrap.dedent(
    """
    import sys
    import numpy as np
    import hormodular
    rows = [line.split() for line in open(sys.argv[2], encoding="utf-8")
            if line.strip() and not line.startswith("#")]
    genes = np.array([float(x) for row in rows for x in row])
    batch = np.tile(genes, (2000, 1))
    print("evaluating", flush=True)
    try:
        hormodular.evaluate(sys.argv[1], batch, eval_time=30, workers=int(sys.argv[3]))
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(3)
    print("finished", flush=True)
    """
)


def interrupted(workers, child_code=CHILD):
    child = subprocess.Popen([sys.executable, "-c", child_code, TRIPOD, TRIPOD_GENOTYPE, str(workers)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "evaluating", child.stderr.read()
        try:
            child.wait(timeout=1.0)  # let it get into the batch
        except subprocess.TimeoutExpired:
            pass
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    return child.returncode, out, err


def test_evaluate_honours_ctrl_c_between_evaluations():
    for workers in (1, 2):
        code, out, err = interrupted(workers)
        assert code == 3, (out, err)
        assert out.strip() == "KeyboardInterrupt", (out, err)


# Each of these would run for many minutes; Ctrl-C must end it with KeyboardInterrupt.
LONG_CALLS = {
    "simulate": "hormodular.simulate(sys.argv[1], gaits=os.path.join(os.path.dirname(sys.argv[2])), time=1e5)",
    "simulate with a Python controller": "hormodular.simulate(sys.argv[1], time=1e5, "
                                         "controller=lambda tick, sensors: np.zeros(7))",
    "Simulation.step": "hormodular.Simulation(sys.argv[1]).step(10**8)",
    "evolve": "hormodular.evolve(sys.argv[1], os.path.join(sys.argv[4], 'run'), population=40, generations=1000, "
              "eval_time=30, workers=int(sys.argv[3]))",
}


def test_simulate_evolve_and_step_honour_ctrl_c(tmp_path):
    for name, call in LONG_CALLS.items():
        code = textwrap.dedent(f"""
            import os, sys
            import numpy as np
            import hormodular
            sys.argv.append({str(tmp_path)!r})
            print("evaluating", flush=True)
            try:
                {call}
            except KeyboardInterrupt:
                print("KeyboardInterrupt", flush=True)
                sys.exit(3)
            print("finished", flush=True)
            """)
        code_, out, err = interrupted(2, code)
        assert code_ == 3 and out.strip() == "KeyboardInterrupt", (name, out, err)
    # The interrupted evolution keeps its folder (what it wrote before the interrupt).
    assert (tmp_path / "run").is_dir()
