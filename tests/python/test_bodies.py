# SPDX-License-Identifier: GPL-3.0-or-later
"""Body variation from Python (issue 36): random bodies, Robot.mutate and crossover, their limits and
what they refuse."""
import os

import numpy as np
import pytest

import hormodular

SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TRIPOD = os.path.join(SOURCE, "robots", "multidof-7-tripod.xml")


def depth(robot):
    """Connections from module 0 to the module farthest from it."""
    seen, frontier, d = {0}, [0], 0
    while True:
        nxt = [c.other for m in frontier for c in robot.modules[m].connections if c.other not in seen]
        if not nxt:
            return d
        seen.update(nxt)
        frontier, d = nxt, d + 1


def test_random_bodies_keep_their_limits_and_are_the_same_for_a_seed():
    counts = set()
    for seed in range(60):
        body = hormodular.random_body(seed, limits=(2, 6), max_depth=3)
        assert 2 <= len(body) <= 6 and depth(body) <= 3
        assert body.name == f"random-body-{seed}" and body.operation is None
        assert hormodular.Robot.from_xml(body.to_xml()) == body  # a valid robot file
        counts.add(len(body))
    assert counts == {2, 3, 4, 5, 6}
    assert hormodular.random_body(7) == hormodular.random_body(7)
    assert len({hormodular.random_body(seed).to_xml() for seed in range(10)}) > 5
    assert hormodular.random_body(np.int64(3), limits=(np.int32(4), 4), name="four").name == "four"
    assert hormodular.random_body(np.float64(5)).name == "random-body-5"


def test_mutate_gives_a_valid_child_and_says_which_mutation():
    parent = hormodular.random_body(11, limits=(5, 8))
    operations = set()
    for seed in range(40):
        child = parent.mutate(seed, limits=(2, 9), max_depth=6)
        assert isinstance(child, hormodular.Robot) and child.name == parent.name
        assert 2 <= len(child) <= 9 and depth(child) <= 6
        assert hormodular.Robot.from_xml(child.to_xml()) == child
        assert child == parent.mutate(seed, limits=(2, 9), max_depth=6)
        operations.add(child.operation)
    assert operations == {"add", "remove", "turn", "move"}
    grown = parent.mutate(1, operators=["add"], name="grown")
    assert grown.operation == "add" and len(grown) == len(parent) + 1 and grown.name == "grown"
    assert parent.mutate(2, operators="remove").operation == "remove"
    turned = parent.mutate(3, operators=("turn",))
    assert len(turned) == len(parent) and turned != parent
    # A robot from a file varies as well, its child lying as it does (module 0 upside down).
    tripod = hormodular.Robot.from_file(TRIPOD)
    moved = tripod.mutate(1, operators=["move"])
    assert len(moved) == len(tripod) and moved.modules[0].orientation == tripod.modules[0].orientation == (0, 0, 180)


def test_crossover_joins_two_parents():
    a, b = hormodular.random_body(1, limits=(6, 8)), hormodular.random_body(2, limits=(6, 8))
    children = [hormodular.crossover(a, b, seed, limits=(2, 16), name="child") for seed in range(20)]
    assert all(c.operation == "crossover" and c.name == "child" and 2 <= len(c) <= 16 for c in children)
    assert len({c.to_xml() for c in children}) > 5
    assert hormodular.crossover(a, b, 4, limits=(2, 16), name="child") == children[4]
    assert hormodular.crossover(a, b, 4, limits=(2, 16)).name == a.name
    assert hormodular.crossover(TRIPOD, b, 1, limits=(2, 20)).operation == "crossover"


def test_no_valid_child_is_an_error():
    with pytest.raises(hormodular.Error, match="no valid child within limits \\(1, 1\\)"):
        hormodular.snake(1).mutate(1, limits=(1, 1))
    with pytest.raises(hormodular.Error, match="a \\(snake-1\\) has one module"):
        hormodular.crossover(hormodular.snake(1), hormodular.snake(3))
    with pytest.raises(hormodular.Error, match="b \\(snake-1\\) has one module"):
        hormodular.crossover(hormodular.snake(3), hormodular.snake(1))
    with pytest.raises(hormodular.Error, match="no body of 12 modules within a depth of 1"):
        hormodular.random_body(1, limits=(12, 12), max_depth=1)


BAD_VALUES = [
    (dict(seed=-1), "seed: -1 is out of range"),
    (dict(seed=float("nan")), "seed: nan is not a finite number"),
    (dict(seed=float("inf")), "seed: inf is not a finite number"),
    (dict(seed=2**40), "seed: .* is out of range"),
    (dict(seed=2.5), "seed: 2.5 is not a whole number"),
    (dict(limits=(3, 2)), "limits: the minimum module count 3 is above the maximum 2"),
    (dict(limits=(0, 5)), "limits\\[0\\]: 0 is out of range \\(expected a whole number in \\[1, 250\\]\\)"),
    (dict(limits=(1, 251)), "limits\\[1\\]: 251 is out of range"),
    (dict(limits=(-1, 5)), "limits\\[0\\]: -1 is out of range"),
    (dict(max_depth=0), "max_depth: 0 is out of range"),
    (dict(max_depth=10**9), "max_depth: 1e\\+09 is out of range"),
]

BAD_TYPES = [
    (dict(seed="1"), "seed must be a number"),
    (dict(seed=None), "seed must be a number"),
    (dict(seed=True), "seed must be a number, not True"),
    (dict(limits=5), "limits must be \\(min, max\\)"),
    (dict(limits=(1, 2, 3)), "limits must be \\(min, max\\)"),
    (dict(limits="2:5"), "limits must be \\(min, max\\)"),
    (dict(limits=(2.5, 5)), "limits\\[0\\] must be a whole number"),
    (dict(limits=(2, float("nan"))), "limits\\[1\\] must be a whole number"),
    (dict(limits=(True, 5)), "limits\\[0\\] must be a whole number"),
    (dict(max_depth=1.5), "max_depth must be a whole number"),
    (dict(max_depth="3"), "max_depth must be a whole number"),
    (dict(name=3), "name must be a non-empty string"),
    (dict(name=""), "name must be a non-empty string"),
]


@pytest.mark.parametrize("call", ["mutate", "crossover", "random_body"])
@pytest.mark.parametrize("arguments,message", BAD_VALUES)
def test_bad_values_are_errors_naming_the_argument(call, arguments, message):
    with pytest.raises(hormodular.Error, match=message):
        make(call, **arguments)


@pytest.mark.parametrize("call", ["mutate", "crossover", "random_body"])
@pytest.mark.parametrize("arguments,message", BAD_TYPES)
def test_wrong_types_are_type_errors_naming_the_argument(call, arguments, message):
    with pytest.raises(TypeError, match=message):
        make(call, **arguments)


def make(call, **arguments):
    parent = hormodular.random_body(3, limits=(4, 6))
    if call == "mutate":
        return parent.mutate(**arguments)
    if call == "crossover":
        return hormodular.crossover(parent, hormodular.snake(4), **arguments)
    return hormodular.random_body(**arguments)


@pytest.mark.parametrize("operators,error,message", [
    (["grow"], hormodular.Error, 'operators: "grow" is not a body operator \\(known: add, remove, turn, move or '
                                 'crossover\\)'),
    ("Add", hormodular.Error, 'operators: "Add" is not a body operator'),
    ([], hormodular.Error, "operators: the list is empty"),
    (["crossover"], hormodular.Error, 'operators: "crossover" takes two parents'),
    ([1], TypeError, "operators must be names of mutations"),
    (5, TypeError, "operators must be None or names of mutations"),
    ([None], TypeError, "operators must be names of mutations"),
])
def test_bad_operators_are_refused(operators, error, message):
    with pytest.raises(error, match=message):
        hormodular.snake(3).mutate(1, operators=operators)


def test_wrong_parents_are_type_errors():
    with pytest.raises(TypeError, match="a must be a Robot"):
        hormodular.crossover(3, hormodular.snake(2))
    with pytest.raises(TypeError, match="b must be a Robot"):
        hormodular.crossover(hormodular.snake(2), None)
    with pytest.raises(TypeError):
        hormodular.random_body(1, (2, 5))  # the limits are keyword-only
