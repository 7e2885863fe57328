"""Property tests with the mutation generator of tools/fuzz.py: mutated built-in robot files are
refused only with KinegenErrors that name the file, and accepted serial files have the FK of the
dense NumPy reference. Bounded and deterministic (derandomized, fixed example counts)."""
import dataclasses
import importlib.util
import sys
from datetime import timedelta
from pathlib import Path

import numpy as np
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import kinegen
from kinegen.model import Robot, numeric_chain


def _load_fuzz():
    path = Path(__file__).resolve().parents[2] / "tools" / "fuzz.py"
    spec = importlib.util.spec_from_file_location("kinegen_tools_fuzz", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


fuzz = _load_fuzz()
BOUNDED = dict(deadline=timedelta(seconds=10), derandomize=True, database=None,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])


def explain(case, outcome) -> str:
    return f"{outcome.where}\n{outcome.detail}\n--- mutated from {case.origin}:\n{case.text[:3000]}"


@settings(max_examples=220, **BOUNDED)
@given(case=st.one_of(fuzz.cases(), fuzz.urdf_cases()))
def test_mutated_robot_files_fail_only_with_kinegen_errors(case):
    outcome = fuzz.run_case(case)
    assert outcome.kind in ("accepted", "refused"), explain(case, outcome)


FK_BUDGET = {"left": 10}  # FK comparisons (SymPy evaluation) for at most this many accepted robots


@settings(max_examples=20, **BOUNDED)
@given(case=fuzz.cases(value_only=True))
def test_accepted_mutations_have_the_reference_fk(case):
    outcome = fuzz.run_case(case)
    assert outcome.kind in ("accepted", "refused"), explain(case, outcome)
    if outcome.kind == "accepted" and isinstance(outcome.robot, Robot) and FK_BUDGET["left"] > 0:
        FK_BUDGET["left"] -= 1
        assert fuzz.fk_error(outcome.robot, np.random.default_rng(7)) < 1e-9, case.text


def test_the_fk_comparison_sees_a_wrong_model():
    robot = kinegen.robot("puma560")
    assert fuzz.fk_error(robot, np.random.default_rng(1)) < 1e-12
    joints = list(robot.joints)
    joints[2] = dataclasses.replace(joints[2], a=joints[2].a + sp.Rational(1, 100))
    assert fuzz.fk_error(dataclasses.replace(robot, joints=tuple(joints)), np.random.default_rng(1),
                         chain=numeric_chain(robot)) > 1e-3


def test_the_toml_writer_round_trips_every_builtin():
    import tomllib
    for name, text in fuzz.TEXTS.items():
        data = tomllib.loads(text)
        assert tomllib.loads(fuzz.toml_text(data)) == data, name
    hostile = {"s": "a\"b\\c\x00\n", "f": [float("inf"), -0.0, 5e-324], "k": {"a b": {"": True}}}
    back = tomllib.loads(fuzz.toml_text(hostile))
    assert back["s"] == hostile["s"] and back["k"] == hostile["k"] and back["f"][0] == float("inf")
