"""kinegen.load(robot, kernels=[...]) and `kinegen build/ops --kernels`: only the quantities asked for."""
import numpy as np
import pytest

import kinegen
import kinegen.pipeline
from kinegen.cli import main
from kinegen.errors import UnknownQuantityError
from kinegen.kind import kind_of
from kinegen.model import numeric_chain
from kinegen.reference import kinematics


def test_selected_kernels_only_and_in_fixed_order():
    k = kinegen.load("planar2r", kernels=["rnea", "fk"])
    assert k.quantities == ["fk", "rnea"]
    with pytest.raises(AttributeError):
        k.jacobian
    q = np.array([0.3, -0.7])
    assert np.allclose(k.fk(q), kinematics.fk(numeric_chain(k.robot), q), rtol=0, atol=1e-12)


def test_selection_bundle_differs_from_default_and_is_cached_separately():
    full = kinegen.load("planar2r")
    part = kinegen.load("planar2r", kernels=["fk"])
    assert part.quantities == ["fk"] and "rnea" in full.quantities
    assert part.cache_entry != full.cache_entry


@pytest.mark.parametrize("bad", [["nope"], "fk", [], [3]])
def test_bad_selection_is_refused_by_name(bad):
    with pytest.raises(UnknownQuantityError, match="kernels|nope"):
        kinegen.load("planar2r", kernels=bad)


def test_optional_quantities_are_not_in_the_default_set():
    robot = kinegen.robot("puma560")
    kind = kind_of(robot)
    default = kind.selection(robot)
    assert set(default) == set(kind.quantities(robot)) - kind.optional


def test_cli_ops_and_build_take_kernels(capsys):
    assert main(["ops", "planar2r", "--kernels", "fk", "rnea"]) == 0
    out = capsys.readouterr().out
    assert "planar2r_fk " in out and "planar2r_rnea " in out and "planar2r_jacobian " not in out
    assert main(["build", "planar2r", "--kernels", "fk"]) == 0
    assert "built planar2r (fk)" in capsys.readouterr().out
    assert main(["ops", "planar2r", "--kernels", "nope"]) != 0
    assert "nope" in capsys.readouterr().err


def test_ops_names_a_kernel_it_cannot_derive_instead_of_failing(capsys):
    """handbook6r has no inertial data: forward dynamics is singular, the rest is counted."""
    assert main(["ops", "handbook6r"]) == 0
    out = capsys.readouterr().out
    assert "handbook6r_rnea " in out and "handbook6r_forward_dynamics: not derived: " in out


def test_ops_says_which_form_each_kernel_got(capsys):
    assert main(["ops", "puma560", "--kernels", "rnea", "mass_matrix", "jacobian_det"]) == 0
    out = capsys.readouterr().out
    rows = {line.split("|")[1].strip(): line.split("|")[-2].strip() for line in out.splitlines() if line.startswith("| puma560_")}
    kernels = {q: kinegen.pipeline.derive(kinegen.robot("puma560"), q) for q in rows_names(rows)}
    assert rows["puma560_rnea"] == kernels["rnea"].meta["form"]
    assert rows["puma560_jacobian_det"] == "factored"
    assert main(["ops", "puma560", "--kernels", "rnea", "--format", "json"]) == 0
    import json
    assert json.loads(capsys.readouterr().out)["chosen_form"]["rnea"] == kernels["rnea"].meta["form"]


def rows_names(rows):
    return [name.removeprefix("puma560_") for name in rows]
