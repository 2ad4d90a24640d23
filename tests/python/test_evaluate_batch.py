# SPDX-License-Identifier: GPL-3.0-or-later
"""evaluate() over (robot, genotype) pairs of different bodies, and with a closed-loop gait model
(issue 36): the numbers of each robot alone and of evolve, for any number of workers; bad input
refused in our words, naming the pair."""
import math
import os

import numpy as np
import pytest

import hormodular
from hormodular import evolution

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")
WALKER = os.path.join(SOURCE, "robots", "walker-6.xml")
TRIPOD_GENOTYPE = os.path.join(SOURCE, "gaits", "thesis", "multidof-7-tripod.genotype")


def tripod_genes():
    """The thesis' tripod gait (22 genes)."""
    rows = [line.split() for line in open(TRIPOD_GENOTYPE, encoding="utf-8") if line.strip() and line[0] not in "#%"]
    return np.array([float(x) for row in rows for x in row])


GENES = tripod_genes()


def random_genotypes(robot, count, seed):
    lower, upper = hormodular.default_bounds(robot)
    return np.random.default_rng(seed).uniform(lower, upper, size=(count, lower.size))


def random_cpg_genotype(robot, seed):
    """A cpg genotype (A O Phi K per module, then f) of sinusoid genes and a coupling K per module."""
    genes = random_genotypes(robot, 1, seed)[0]
    modules = len(hormodular.Robot.from_file(robot))
    couplings = np.random.default_rng(seed + 100).uniform(0, 2, size=(modules, 1))
    return np.concatenate([np.hstack([genes[:-1].reshape(modules, 3), couplings]).ravel(), genes[-1:]])


def test_pairs_of_two_robots_equal_each_robot_alone():
    tripod = random_genotypes(TRIPOD, 2, seed=1)
    walker = random_genotypes(WALKER, 2, seed=2)
    pairs = [(TRIPOD, tripod[0]), (WALKER, walker[0]), (TRIPOD, tripod[1]), (WALKER, walker[1])]
    mixed = hormodular.evaluate(pairs=pairs, eval_time=1)
    assert mixed.shape == (4,) and mixed.dtype == float
    alone_tripod = hormodular.evaluate(TRIPOD, tripod, eval_time=1)
    alone_walker = hormodular.evaluate(WALKER, walker, eval_time=1)
    assert np.array_equal(mixed, [alone_tripod[0], alone_walker[0], alone_tripod[1], alone_walker[1]])
    assert len(set(mixed.tolist())) == 4  # four gaits, four speeds: the order is the one given
    # Robots made in code, the robot objects themselves and tuples of lists: the same numbers.
    robot = hormodular.Robot.from_file(WALKER)
    assert hormodular.evaluate(pairs=((robot, list(walker[1])),), eval_time=1)[0] == alone_walker[1]


def test_pairs_do_not_depend_on_the_number_of_workers():
    pairs = [(TRIPOD, g) for g in random_genotypes(TRIPOD, 3, seed=3)] + \
            [(WALKER, g) for g in random_genotypes(WALKER, 2, seed=4)]
    one = hormodular.evaluate(pairs=pairs, eval_time=1, workers=1)
    assert np.array_equal(one, hormodular.evaluate(pairs=pairs, eval_time=1, workers=2))
    assert np.array_equal(one, hormodular.evaluate(pairs=pairs, eval_time=1, workers=5))  # more workers than pairs
    closed = [(TRIPOD, random_cpg_genotype(TRIPOD, 5)), (WALKER, random_cpg_genotype(WALKER, 6))]
    one = hormodular.evaluate(pairs=closed, eval_time=1.5, gait_model="cpg", workers=1)
    assert np.array_equal(one, hormodular.evaluate(pairs=closed, eval_time=1.5, gait_model="cpg", workers=2))


def test_a_robot_given_twice_is_compiled_once():
    """The same robot, an equal one and the same path share one handle, whose compiled model the
    C++ side keeps (RobotHandle::pool): one model per distinct robot in a call."""
    genes = random_genotypes(TRIPOD, 1, seed=7)[0]
    robot = hormodular.Robot.from_file(TRIPOD)
    groups = evolution._pair_groups([(robot, genes), (TRIPOD, genes), (hormodular.Robot.from_file(TRIPOD), genes),
                                     (TRIPOD, genes), (WALKER, random_genotypes(WALKER, 1, seed=7)[0])])
    handles = [handle for handle, _, _ in groups]
    assert all(h is handles[0] for h in handles[:4]) and handles[4] is not handles[0]
    assert [where for _, _, where in groups] == [f"pairs[{i}]" for i in range(5)]


@pytest.mark.parametrize("gait_model,protocol", [("sinusoid", "tree"), ("cpg", "tree"), ("cpg", "thesis"),
                                                 ("cpg-feedback", "tree")])
def test_evolves_best_genotype_evaluated_again_is_its_best_speed(tmp_path, gait_model, protocol):
    """What evolve reports as its best is what evaluate gives for its best genotype, from the result,
    from best.genotype and as a pair: the same simulation, keyed by the same protocol."""
    result = hormodular.evolve(TRIPOD, tmp_path / "run", population=6, generations=1, eval_time=2, seed=3,
                               gait_model=gait_model, protocol=protocol)
    best = result["best_genotype"]
    assert best.size == (3 + {"sinusoid": 0, "cpg": 1, "cpg-feedback": 3}[gait_model]) * 7 + 1
    speed = result["best_speed_cm_s"]
    assert speed != 0
    options = dict(eval_time=2, gait_model=gait_model, protocol=protocol)
    assert hormodular.evaluate(TRIPOD, best, **options)[0] == speed
    from_file = hormodular.load_genotype(tmp_path / "run" / "best.genotype", gait_model=gait_model)
    again = hormodular.evaluate(pairs=[(TRIPOD, from_file), (hormodular.Robot.from_file(TRIPOD), best)], **options)
    assert again.tolist() == [speed, speed]


def test_a_closed_loop_gait_model_runs_the_hormone_controller():
    """A cpg genotype of K = 0 is the sinusoid's genes run by the hormone controller, which takes its
    time to discover the robot: not the open-loop number."""
    genes = random_genotypes(TRIPOD, 1, seed=9)[0]
    cpg = np.concatenate([np.hstack([genes[:-1].reshape(7, 3), np.zeros((7, 1))]).ravel(), genes[-1:]])
    open_loop = hormodular.evaluate(TRIPOD, genes, eval_time=2)[0]
    closed = hormodular.evaluate(TRIPOD, cpg, eval_time=2, gait_model="cpg")[0]
    assert math.isfinite(closed) and closed != open_loop
    with pytest.raises(hormodular.Error, match=r"^genotypes row 0: expected 29 genes for 7 modules \(A O Phi K"):
        hormodular.evaluate(TRIPOD, genes, eval_time=2, gait_model="cpg")
    with pytest.raises(hormodular.Error, match=r"^pairs\[0\]: expected 22 genes for 7 modules"):
        hormodular.evaluate(pairs=[(TRIPOD, cpg)], eval_time=2)


def test_an_empty_list_of_pairs_is_an_empty_batch():
    for pairs in ([], ()):
        speeds = hormodular.evaluate(pairs=pairs, eval_time=1)
        assert speeds.shape == (0,) and speeds.dtype == float
    assert hormodular.evaluate(TRIPOD, np.zeros((0, 22)), eval_time=1).shape == (0,)  # as an empty batch


@pytest.mark.parametrize("pairs,error,message", [
    ("robots", TypeError, r"^pairs must be a list of \(robot, genotype\) pairs, not 'robots'"),
    (iter([]), TypeError, r"^pairs must be a list of \(robot, genotype\) pairs"),
    ({TRIPOD: None}, TypeError, r"^pairs must be a list of \(robot, genotype\) pairs"),
    ([TRIPOD], TypeError, r"^pairs\[0\] must be a \(robot, genotype\) pair, not '"),
    ([(TRIPOD, GENES), (TRIPOD,)], TypeError, r"^pairs\[1\] must be a \(robot, genotype\) pair"),
    ([(TRIPOD, "genotype", 2)], TypeError, r"^pairs\[0\] must be a \(robot, genotype\) pair"),
    ([None], TypeError, r"^pairs\[0\] must be a \(robot, genotype\) pair, not None"),
    ([(3, [1, 2])], TypeError, r"^pairs\[0\]: the robot must be a Robot or a robot file's path, not 3"),
    ([(TRIPOD, "abc")], TypeError, r"^pairs\[0\] genotype"),
    ([(TRIPOD, [[1, 2], [3, 4]])], ValueError, r"^pairs\[0\]: expected one genotype \(a row of genes\), got an array "
                                               r"of shape \(2, 2\)"),
    ([(TRIPOD, 5.0)], ValueError, r"^pairs\[0\]: expected one genotype"),
    ([(TRIPOD, GENES), ("/nonexistent/robot.xml", [1])], hormodular.Error, r"nonexistent/robot\.xml"),
])
def test_pairs_that_are_not_pairs_are_refused(pairs, error, message):
    with pytest.raises(error, match=message):
        hormodular.evaluate(pairs=pairs, eval_time=1)


def test_a_genotype_of_the_wrong_width_names_its_pair():
    genes = GENES
    walker = random_genotypes(WALKER, 1, seed=1)[0]
    with pytest.raises(hormodular.Error, match=r"^pairs\[2\]: expected 19 genes for 6 modules \(A O Phi per module, "
                                               r"then f\), got 22$"):
        hormodular.evaluate(pairs=[(TRIPOD, genes), (WALKER, walker), (WALKER, genes)], eval_time=1)
    with pytest.raises(hormodular.Error, match=r"^pairs\[1\]: expected 22 genes for 7 modules .*got 19$"):
        hormodular.evaluate(pairs=[(TRIPOD, genes), (TRIPOD, walker)], eval_time=1)
    bad = genes.copy()
    bad[-1] = float("nan")
    with pytest.raises(hormodular.Error, match=r"^pairs\[1\].*frequency"):
        hormodular.evaluate(pairs=[(TRIPOD, genes), (TRIPOD, bad)], eval_time=1)
    with pytest.raises(hormodular.Error, match=r"^pairs\[0\]: .*the thesis protocol does not recognise this robot"):
        hormodular.evaluate(pairs=[(WALKER, random_cpg_genotype(WALKER, 1))], eval_time=1, gait_model="cpg",
                            protocol="thesis")


def test_unknown_gait_models_and_protocols_are_the_registrys_words():
    genes = GENES
    known = sorted(hormodular.gait_models())
    for call in (lambda model: hormodular.evaluate(TRIPOD, genes, eval_time=1, gait_model=model),
                 lambda model: hormodular.evaluate(pairs=[(TRIPOD, genes)], eval_time=1, gait_model=model)):
        with pytest.raises(hormodular.Error) as caught:
            call("square")
        assert str(caught.value) == f'gait_model: "square" is not a gait model (known: {", ".join(known[:-1])} ' \
                                    f'or {known[-1]})'
        with pytest.raises(ValueError, match=r"^gait_model: the value is empty"):
            call("")
        with pytest.raises(TypeError, match=r"^gait_model must be a registered gait model's name \(str\), not 3"):
            call(3)
    with pytest.raises(hormodular.Error, match=r'^protocol: "spiral" is not a protocol \(.*thesis.*tree\)'):
        hormodular.evaluate(TRIPOD, genes, eval_time=1, protocol="spiral")
    with pytest.raises(ValueError, match=r"^protocol: the value is empty"):
        hormodular.evaluate(TRIPOD, genes, eval_time=1, protocol="")
    with pytest.raises(TypeError, match=r"^protocol must be"):
        hormodular.evaluate(TRIPOD, genes, eval_time=1, protocol=None)


@pytest.mark.parametrize("workers,error,message", [
    (0, hormodular.Error, r"^workers: 0 is out of range"),
    (-1, hormodular.Error, r"^workers: -1 is out of range"),
    (1025, hormodular.Error, r"^workers: 1025 is out of range"),
    (float("nan"), TypeError, r"^workers must be a whole number \(int\), not nan"),
    (1.5, TypeError, r"^workers must be a whole number"),
    (True, TypeError, r"^workers must be a whole number"),
    ("2", TypeError, r"^workers must be a whole number"),
])
def test_bad_workers_are_refused_in_both_forms(workers, error, message):
    genes = GENES
    with pytest.raises(error, match=message):
        hormodular.evaluate(TRIPOD, genes, eval_time=1, workers=workers)
    with pytest.raises(error, match=message):
        hormodular.evaluate(pairs=[(TRIPOD, genes)], eval_time=1, workers=workers)
    with pytest.raises(error, match=message):  # checked before the batch: an empty one too
        hormodular.evaluate(pairs=[], eval_time=1, workers=workers)


@pytest.mark.parametrize("eval_time,error,message", [
    (float("nan"), hormodular.Error, r"^eval_time: nan is not a finite number"),
    (float("inf"), hormodular.Error, r"^eval_time: inf is not a finite number"),
    (0, hormodular.Error, r"^eval_time: 0 is out of range \(expected a number in \(0, 3600\] s\)"),
    (-1, hormodular.Error, r"^eval_time: -1 is out of range"),
    (1e300, hormodular.Error, r"^eval_time: 1e\+300 is out of range"),
    (10 ** 400, hormodular.Error, r"^eval_time: .* (is not a finite number|is out of range)"),
    (None, TypeError, r"^eval_time must be a number, not None"),
    ("1", TypeError, r"^eval_time must be a number, not '1'"),
])
def test_bad_evaluation_times_are_refused_in_both_forms(eval_time, error, message):
    genes = GENES
    with pytest.raises(error, match=message):
        hormodular.evaluate(TRIPOD, genes, eval_time=eval_time)
    with pytest.raises(error, match=message):
        hormodular.evaluate(pairs=[(TRIPOD, genes)], eval_time=eval_time, gait_model="cpg")


def test_the_two_forms_do_not_mix():
    genes = GENES
    with pytest.raises(TypeError, match=r"^evaluate\(\): give a robot and its genotypes, or pairs=.*not both"):
        hormodular.evaluate(TRIPOD, genes, pairs=[(TRIPOD, genes)], eval_time=1)
    with pytest.raises(TypeError, match=r"not both"):
        hormodular.evaluate(TRIPOD, pairs=[(TRIPOD, genes)], eval_time=1)
    with pytest.raises(TypeError, match=r"^evaluate\(\) needs a robot and its genotypes, or pairs="):
        hormodular.evaluate(eval_time=1)
    with pytest.raises(TypeError, match=r"^evaluate\(\) needs a robot and its genotypes"):
        hormodular.evaluate(TRIPOD, eval_time=1)
    # The pairs as the first argument: the message says where they go.
    with pytest.raises(TypeError, match=r"for several robots give pairs=\[\(robot, genotype\), \.\.\.\]"):
        hormodular.evaluate([(TRIPOD, genes)], eval_time=1)
