# SPDX-License-Identifier: GPL-3.0-or-later
"""The type stub (hormodular/__init__.pyi) against the package it types: every public name, every
function's and method's parameters and defaults, every dataclass field and enum member, read from
the stub with `ast` and from the package with `inspect`. The stub cannot drift from the code."""
import ast
import dataclasses
import enum
import inspect
import os
import re

import pytest

import hormodular

PACKAGE = os.path.dirname(hormodular.__file__)
SOURCE = os.environ.get("HORMODULAR_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
STUB = ast.parse(open(os.path.join(PACKAGE, "__init__.pyi"), encoding="utf-8").read())
ANY_DEFAULT = object()  # `= ...` in the stub: a default the stub does not spell out
NO_DEFAULT = inspect.Parameter.empty
# Type aliases the stub defines for its own annotations: not names of the package.
# Classes whose constructor the package calls, not you (Robot(handle): use Robot.from_file and the others).
INTERNAL_CONSTRUCTORS = {"Robot"}
STUB_ALIASES = {"PathLike", "ArrayLike", "ConnectorLike", "RobotLike", "Payload", "Controller", "Genotype"}


def stub_names(body):
    """Name -> node of what a module or class body of the stub defines."""
    names = {}
    for node in body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
        elif isinstance(node, ast.Assign):
            names.update({t.id: node for t in node.targets if isinstance(t, ast.Name)})
    return names


STUB_TOP = stub_names(STUB.body)


def value_of(node):
    if node is None:
        return NO_DEFAULT
    if isinstance(node, ast.Constant) and node.value is Ellipsis:
        return ANY_DEFAULT
    return ast.literal_eval(node)


def decorators(node):
    return {ast.unparse(d.func if isinstance(d, ast.Call) else d) for d in node.decorator_list}


def stub_parameters(function):
    """(name, kind, default) of a stub's function."""
    a = function.args
    P = inspect.Parameter
    positional = ([(arg, P.POSITIONAL_ONLY) for arg in a.posonlyargs]
                  + [(arg, P.POSITIONAL_OR_KEYWORD) for arg in a.args])
    defaults = [None] * (len(positional) - len(a.defaults)) + a.defaults
    parameters = [(arg.arg, kind, value_of(d)) for (arg, kind), d in zip(positional, defaults)]
    if a.vararg:
        parameters.append((a.vararg.arg, P.VAR_POSITIONAL, NO_DEFAULT))
    parameters += [(arg.arg, P.KEYWORD_ONLY, value_of(d)) for arg, d in zip(a.kwonlyargs, a.kw_defaults)]
    if a.kwarg:
        parameters.append((a.kwarg.arg, P.VAR_KEYWORD, NO_DEFAULT))
    return parameters


def split_top_level(text):
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    return [p.strip() for p in parts + [text[start:]] if p.strip()]


def runtime_parameters(function):
    """(name, kind, default) of a function of the package; for one of _core (pybind11, which has no
    signature to inspect) from the signature line pybind11 writes atop its docstring. None when
    there is none to read (an overloaded function, a type with no constructor of its own)."""
    if inspect.isfunction(function) or inspect.ismethod(function):
        return [(p.name, p.kind, p.default) for p in inspect.signature(function).parameters.values()]
    first = (getattr(function, "__doc__", None) or "").split("\n", 1)[0]
    name = getattr(function, "__name__", "")
    if not first.startswith(name + "(") or "Overloaded function" in (function.__doc__ or ""):
        return None
    inside = first[len(name) + 1:first.rindex(")")]
    parameters = []
    for part in split_top_level(inside):
        name_and_type, _, default = part.partition(" = ")
        parameters.append((name_and_type.split(":")[0].strip(), inspect.Parameter.POSITIONAL_OR_KEYWORD,
                           ast.literal_eval(default) if default else NO_DEFAULT))
    return parameters


def check_parameters(where, stub, runtime, pybind=False):
    assert runtime is not None, f"{where}: the stub types a call the package has no signature for"
    if pybind:  # pybind11 writes no kinds, and an argument it calls argN has no name: positional only in the stub
        P = inspect.Parameter
        assert len(stub) == len(runtime), f"{where}: parameters differ"
        unnamed = [bool(re.fullmatch(r"arg\d+", name)) for name, _, _ in runtime]
        for (name, kind, _), no_name in zip(stub, unnamed):
            assert kind == P.POSITIONAL_ONLY or not no_name, f"{where}: {name} has no name in _core: end it with /"
        stub = [(r[0] if no_name else n, P.POSITIONAL_OR_KEYWORD, d)
                for (n, _, d), r, no_name in zip(stub, runtime, unnamed)]
        runtime = [(n, P.POSITIONAL_OR_KEYWORD, d) for n, _, d in runtime]
    assert [(n, k) for n, k, _ in stub] == [(n, k) for n, k, _ in runtime], f"{where}: parameters differ"
    for (name, _, written), (_, _, actual) in zip(stub, runtime):
        if written is ANY_DEFAULT:
            assert actual is not NO_DEFAULT, f"{where}: {name} has a default in the stub only"
        else:
            assert written == actual and type(written) is type(actual), \
                f"{where}: {name}'s default is {actual!r}, the stub says {written!r}"


def check_dataclass(name, node, runtime):
    assert "dataclass" in decorators(node), f"{name}: a dataclass, typed in the stub as a plain class"
    frozen = any(isinstance(d, ast.Call) and any(k.arg == "frozen" and k.value.value for k in d.keywords)
                 for d in node.decorator_list)
    assert frozen == runtime.__dataclass_params__.frozen, f"{name}: frozen differs"
    fields = [n for n in node.body if isinstance(n, ast.AnnAssign)]
    assert [f.target.id for f in fields] == [f.name for f in dataclasses.fields(runtime)], f"{name}: fields differ"
    for written, field in zip(fields, dataclasses.fields(runtime)):
        actual = field.default if field.default is not dataclasses.MISSING else (
            field.default_factory() if field.default_factory is not dataclasses.MISSING else NO_DEFAULT)
        stub_default = value_of(written.value)
        if stub_default is ANY_DEFAULT:
            assert actual is not NO_DEFAULT, f"{name}.{field.name} has a default in the stub only"
        else:
            assert stub_default == actual, \
                f"{name}.{field.name}'s default is {actual!r}, the stub says {stub_default!r}"


def public_members(runtime):
    """The members a class defines itself (not object's, not inherited from a base the stub names)."""
    return {n for n in vars(runtime) if not n.startswith("_") or n in ("__init__", "__len__", "__getitem__")}


def stub_base_members(node):
    members = set()
    for base in node.bases:
        base = base.value if isinstance(base, ast.Subscript) else base
        members |= set(dir(eval(ast.unparse(base), {"enum": enum, "str": str, "list": list})))  # noqa: S307
    return members


def check_class(name, node, runtime):
    members = stub_names(node.body)
    pybind = runtime.__module__ == "hormodular._core"
    if dataclasses.is_dataclass(runtime):
        check_dataclass(name, node, runtime)
    elif isinstance(runtime, enum.EnumMeta) or pybind and hasattr(runtime, "__members__"):
        assert set(members) == set(runtime.__members__), f"{name}: enum members differ"
        for member, written in members.items():
            if isinstance(written, ast.Assign):
                assert ast.literal_eval(written.value) == runtime.__members__[member].value, f"{name}.{member}"
        return
    inherited = stub_base_members(node)
    for member in public_members(runtime) - set(members) - inherited:
        if member == "__init__" and (dataclasses.is_dataclass(runtime) or runtime_parameters(runtime.__init__) is None
                                     or name in INTERNAL_CONSTRUCTORS):
            continue  # made by @dataclass, no constructor of its own, or one the package calls
        pytest.fail(f"{name}.{member} is not in the stub")
    for member, written in members.items():
        if isinstance(written, ast.AnnAssign):  # an attribute: on the class, a field, or set in __init__
            assert (hasattr(runtime, member) or dataclasses.is_dataclass(runtime)
                    or member in runtime.__init__.__code__.co_names), f"{name}.{member}: no such attribute"
            continue
        if not isinstance(written, ast.FunctionDef):
            continue
        assert member in vars(runtime), f"{name}.{member}: in the stub, not in the class"
        actual = inspect.getattr_static(runtime, member)
        kinds = decorators(written)
        assert ("property" in kinds) == isinstance(actual, property), f"{name}.{member}: property or not"
        assert ("classmethod" in kinds) == isinstance(actual, classmethod), f"{name}.{member}: classmethod or not"
        if isinstance(actual, property):
            continue
        parameters = stub_parameters(written)
        if isinstance(actual, classmethod):  # bound: the signature has no cls
            check_parameters(f"{name}.{member}", parameters[1:], runtime_parameters(getattr(runtime, member)))
        else:
            check_parameters(f"{name}.{member}", parameters, runtime_parameters(actual), pybind)


def test_every_public_name_is_in_the_stub_and_the_stub_names_only_public_names():
    public = set(hormodular.__all__)
    assert public - set(STUB_TOP) == set(), "public names not in __init__.pyi"
    assert set(STUB_TOP) - public - STUB_ALIASES == set(), "names in __init__.pyi that are not in hormodular.__all__"
    assert STUB_ALIASES.isdisjoint(public)


@pytest.mark.parametrize("name", sorted(n for n in hormodular.__all__ if inspect.isclass(getattr(hormodular, n))))
def test_a_class_in_the_stub_has_the_members_and_signatures_of_the_class(name):
    node = STUB_TOP[name]
    assert isinstance(node, ast.ClassDef), f"{name} is a class, not a {type(node).__name__} in the stub"
    check_class(name, node, getattr(hormodular, name))


@pytest.mark.parametrize("name", sorted(n for n in hormodular.__all__ if inspect.isfunction(getattr(hormodular, n))))
def test_a_function_in_the_stub_has_the_parameters_and_defaults_of_the_function(name):
    node = STUB_TOP[name]
    assert isinstance(node, ast.FunctionDef), f"{name} is a function, not a {type(node).__name__} in the stub"
    check_parameters(name, stub_parameters(node), runtime_parameters(getattr(hormodular, name)))


def test_the_other_public_names_are_typed_as_what_they_are():
    assert ast.unparse(STUB_TOP["__version__"].annotation) == "str"
    assert isinstance(hormodular.__version__, str)
    assert ast.unparse(STUB_TOP["HORMONE_DTYPE"].annotation) == "np.dtype"
    assert isinstance(hormodular.HORMONE_DTYPE, __import__("numpy").dtype)


def test_the_checks_catch_a_drifted_stub():
    """The checks fail on a stub that differs in a parameter, a default, a field or a member."""
    drifted = ast.parse("def simulate(robot, genotype=None, *, time: float = 20.0): ...\n"
                        "class Settings:\n    module: str = 'thesis'\n"
                        "class Robot:\n    def to_xml(self, folder): ...\n").body
    with pytest.raises(AssertionError, match="parameters differ"):
        check_parameters("simulate", stub_parameters(drifted[0]), runtime_parameters(hormodular.simulate))
    with pytest.raises(AssertionError, match="default is 30.0, the stub says 20.0"):
        check_parameters("evaluate", stub_parameters(ast.parse(
            "def evaluate(robot=None, genotypes=None, eval_time=20.0, workers=1, settings=None, terrain=None, *, "
            "pairs=None, gait_model='sinusoid', protocol='tree'): ...").body[0]),
            runtime_parameters(hormodular.evaluate))
    with pytest.raises(AssertionError, match="plain class"):
        check_class("Settings", drifted[1], hormodular.Settings)
    with pytest.raises((AssertionError, pytest.fail.Exception)):
        check_class("Robot", drifted[2], hormodular.Robot)


def test_the_build_tree_holds_every_file_of_the_package():
    """HORMODULAR_PYTHON_FILES (CMakeLists.txt) lists every file of src/python/hormodular/: none is left
    out of the build tree or the install."""
    source = os.path.join(SOURCE, "src", "python", "hormodular")
    if os.path.realpath(source) == os.path.realpath(PACKAGE):
        pytest.skip("the package is imported from the source tree itself")
    files = {f for f in os.listdir(source) if not f.startswith(".") and f != "__pycache__"}
    assert files - set(os.listdir(PACKAGE)) == set(), "files of the package the build does not copy"
