"""Robot kinds are plug-ins: a kind defined here, outside the library, goes through parse → generate →
build → load → ops/show/demo without any library code knowing it (architecture issue #15)."""
from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from functools import cached_property

import numpy as np
import pytest
import sympy as sp

import kinegen
from kinegen import cli
from kinegen.errors import ModelError, ShapeError, UnknownQuantityError
from kinegen.ir import Builder, Kernel, Tensor, optimize
from kinegen.kind import KINDS, Kind, kind_of, register
from kinegen.pipeline import generate
from kinegen.runtime import KernelSet

TOY_FILE = 'kind = "toy"\nname = "{name}"\ndescription = "a toy kind: y = gain x, z = x^2"\ngain = {gain}\n'


@dataclass(frozen=True)
class Toy:
    name: str
    description: str
    gain: float
    source: str = "<toy>"
    kind = "toy"
    dof = 1
    parameters = ()

    @cached_property
    def model_fingerprint(self) -> str:
        return hashlib.sha256(repr(("toy", self.gain)).encode()).hexdigest()[:16]

    @cached_property
    def fingerprint(self) -> str:
        return hashlib.sha256(repr((self.model_fingerprint, self.name, self.description)).encode()).hexdigest()[:16]


def parse(data, text, source, folder=None) -> Toy:
    gain = data.get("gain")
    if isinstance(gain, bool) or not isinstance(gain, (int, float)):
        raise ModelError("not a number", source=source, field="gain", value=gain, expected="a number")
    return Toy(data["name"], data.get("description", ""), float(gain), source)


def scale(model: Toy, numeric: bool) -> Kernel:
    """Two named outputs from one input: y = gain x (through a named intermediate), z = x²."""
    x = sp.Symbol("x0", real=True)
    b = Builder()
    y = b.let(sp.Rational(repr(model.gain)) * x, "gx")
    return optimize(Kernel("scale", (Tensor("x", (1,), (x,)),),
                           (Tensor("y", (1,), (y,)), Tensor("z", (1,), (x * x,))),
                           tuple(b.assignments), doc="y = gain x and z = x^2"))


TOY = Kind(name="toy", parse=parse, derivations={"scale": scale}, available=lambda m: ["scale"],
           header=lambda m, numeric, kernels: [f"toy robot {m.name}: {m.description}"], runtime=KernelSet,
           summary=lambda m: f"toy {m.name}, gain {m.gain}\n", demo=lambda k: [f"scale(3) = {k.scale(np.array([3.0]))}"],
           numeric_only=True)


@pytest.fixture
def toy_kind():
    register(TOY)
    yield TOY
    KINDS.pop("toy", None)


def test_a_kind_from_outside_the_library_goes_the_whole_way(toy_kind, tmp_path, capsys):
    path = tmp_path / "toy.toml"
    path.write_text(TOY_FILE.format(name="toy1", gain=2.5))
    model = kinegen.robot(path)
    assert kind_of(model) is toy_kind
    bundle = generate(model)
    assert "toy1_scale" in bundle.c_source and "gx" in bundle.c_source  # the named intermediate survived
    for backend in ("c", "numpy"):
        k = kinegen.load(model, backend=backend)
        out = k.scale(np.array([3.0]))
        assert np.allclose(out.y, [7.5]) and np.allclose(out.z, [9.0])
        batch = k.scale(np.array([[1.0], [2.0]]))
        assert np.allclose(batch.y, [[2.5], [5.0]]) and np.allclose(batch.z, [[1.0], [4.0]])
        y, z = np.empty(1), np.empty(1)
        pair = (y, z)
        assert k.scale(np.array([2.0]), out=pair) is pair and y[0] == 5.0 and z[0] == 4.0
    assert kinegen.count(model, "scale").mul == 2
    with pytest.raises(UnknownQuantityError):
        kinegen.count(model, "fk")
    assert cli.main(["ops", str(path)]) == 0
    assert "toy1_scale" in capsys.readouterr().out
    assert cli.main(["show", str(path)]) == 0
    assert "gain 2.5" in capsys.readouterr().out
    assert cli.main(["demo", str(path), "--out", str(tmp_path / "out")]) == 0
    assert "scale(3) = " in capsys.readouterr().out and (tmp_path / "out" / "toy1.c").exists()
    assert cli.main(["plan", str(path), "--from", "0", "--to", "0", "0", "0", "0", "0", "0"]) == 2
    assert "takes serial robots" in capsys.readouterr().err


def test_unknown_kinds_are_named_with_the_known_ones(tmp_path):
    path = tmp_path / "toy.toml"
    path.write_text(TOY_FILE.format(name="toy2", gain=1))
    with pytest.raises(ModelError, match="unknown robot kind.*'serial'.*'gough-stewart'.*'planar-parallel'"):
        kinegen.robot(path)


def test_handles_do_not_share_parameters():
    a = kinegen.load("planar2r", params={"l1": 2.0})
    b = kinegen.load("planar2r")
    assert a.params[0] == 2.0 and b.params[0] == 1.0
    q = np.array([0.3, -0.2])
    assert not np.allclose(a.fk(q), b.fk(q))
    b.params = {"l1": 3.0}
    assert a.params[0] == 2.0


def test_solvers_share_one_frozen_handle_per_parameter_set():
    from kinegen.ik.common import kernels_for
    a, b = kernels_for("planar2r"), kernels_for("planar2r")
    assert a is b and a.frozen
    with pytest.raises(ValueError, match="shared"):
        a.params = {"l1": 2.0}
    other = kernels_for("planar2r", params={"l1": 2.0})
    assert other is not a and other.params[0] == 2.0 and a.params[0] == 1.0
    mine = kinegen.load("planar2r")
    assert mine is not a and not mine.frozen
    with pytest.raises(AttributeError, match="no attribute or quantity 'nope'"):
        mine.nope


def test_outputs_that_share_memory_are_refused(toy_kind, tmp_path):
    path = tmp_path / "toy.toml"
    path.write_text(TOY_FILE.format(name="toy3", gain=2))
    for backend in ("c", "numpy"):
        k = kinegen.load(kinegen.robot(path), backend=backend)
        y = np.empty(1)
        with pytest.raises(ShapeError, match="share memory"):
            k.scale(np.array([1.0]), out=(y, y))


def test_parameters_named_like_derivation_names_change_nothing():
    """A parameter called like a named intermediate (w2_z, the angular velocity of link 2) is a
    different symbol from it (it used to send the scheduler into a loop); one called like a kernel
    input (tau1) is refused."""
    from kinegen.kind import parse_robot
    text = (Path(kinegen.__file__).parent / "robots" / "planar2r.toml").read_text()
    renamed = parse_robot(text.replace('m2 = 1.5', 'w2_z = 1.5').replace('mass = "m2"', 'mass = "w2_z"'))
    plain = kinegen.robot("planar2r")
    q, qd, qdd = np.array([0.3, -0.4]), np.array([0.5, 0.2]), np.array([-0.1, 0.7])
    from kinegen.pipeline import derive
    names = [lhs.name for lhs, _ in derive(renamed, "rnea").assignments]
    assert "w2_z" not in names and "wd2_z" in names  # the intermediate steps aside for the parameter
    a, b = kinegen.load(renamed, backend="numpy"), kinegen.load(plain, backend="numpy")
    assert np.allclose(a.rnea(q, qd, qdd), b.rnea(q, qd, qdd), rtol=1e-13, atol=1e-13)
    with pytest.raises(ModelError, match="reserved"):
        parse_robot(text.replace('m2 = 1.5', 'tau1 = 1.5').replace('mass = "m2"', 'mass = "tau1"'))
