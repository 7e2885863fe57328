"""Inverse-dynamics operation counts beside the published figures for the PUMA 560."""
from __future__ import annotations

import json

from ..errors import SingularError
from ..kind import kind_of
from ..model import Robot
from ..opcount import count_kernel
from .tables import markdown_table

# Published counts (Mu, Ad) for a 6-dof arm / the PUMA 560, as quoted in the issue tracker from
# Corke's Robotics Toolbox manual (general RNE, Kane, ARM) and from measuring SymPyBotics' output.
LITERATURE = [
    ("general recursive Newton-Euler, 6 dof (Corke's manual)", "rnea", (852, 738)),
    ("Kane's equations, 6 dof (Corke's manual)", "rnea", (646, 394)),
    ("ARM, symbolically simplified PUMA RNE (Corke's manual)", "rnea", (224, 174)),
    ("SymPyBotics, PUMA tau (measured)", "rnea", (499, 401)),
    ("SymPyBotics, PUMA M (measured)", "mass_matrix", (407, 323)),
    ("Khalil, customized NE with grouped parameters (quoted in the issue, source not at hand)", "rnea", (160, 113)),
    ("Khalil, customized NE with grouped parameters (quoted in the issue, source not at hand)", "rnea_base", (160, 113)),
    ("ARM, symbolically simplified PUMA RNE (Corke's manual)", "rnea_base", (224, 174)),
]
KERNELS = ("rnea", "gravity", "coriolis", "mass_matrix", "kinetic_energy", "forward_dynamics", "rnea_base",
           "regressor", "regressor_base")
NOTES = {
    "rnea_base": "rnea_base: the base parameters are run-time inputs (beta), so no inertial zero of the robot file "
                 "is exploited; rnea uses the file's data, grouped, with its zeros folded.",
    "regressor": "regressor / regressor_base: Y (N x 10N) and Y_b (N x b, kinegen.base_parameters).",
}


def compute(robot: Robot) -> dict:
    derive = kind_of(robot).derive
    out, split = {}, None
    for name in KERNELS:
        row = {}
        for mode, numeric in (("symbolic", False), ("numeric", True)):
            try:
                kernel = derive(robot, name, numeric)
            except SingularError as exc:  # forward dynamics of massless links
                row[mode] = {"error": str(exc)}
                continue
            row[mode] = count_kernel(kernel).asdict()
            if name == "rnea_base" and numeric:
                beta = next(t for t in kernel.inputs if t.name == "beta").entries
                split = {"parameters": len(beta), "by_parameters": parameter_products(kernel, beta),
                         "mul": row[mode]["mul"]}
        out[name] = row
    return {"robot": robot.name, "dof": robot.dof, "kernels": out, "rnea_base_split": split,
            "literature": [{"what": w, "kernel": k, "mul": m, "add": a} for w, k, (m, a) in LITERATURE]}


def parameter_products(kernel, parameters) -> int:
    """The multiplications of ``kernel`` with a factor made of ``parameters`` only (a base parameter
    or a combination of them, such as XX2R - ZZ2R): in ``rnea_base``, the products by beta. Each
    link's wrench is linear in its own parameters, so these are at least one per parameter per
    wrench component it enters; the other products (the motion recursion and the force
    transformations) do not involve the inertial data."""
    names = set(parameters)

    def visit(e) -> int:
        if e.is_Atom:
            return 0
        kinds = [f.free_symbols <= names for f in e.args if not f.is_number] if e.is_Mul else []
        own = any(kinds) and not all(kinds)  # a parameter factor times a state factor (-b2 is no product)
        return int(own) + sum(visit(a) for a in e.args)

    return sum(visit(e) for e in kernel.expressions())


def markdown(data: dict) -> str:
    cell = lambda c: "not derived: singular M" if "error" in c else f"{c['mul']} / {c['add']}"
    rows = [[k, cell(v["symbolic"]), cell(v["numeric"])] for k, v in data["kernels"].items()]
    out = [f"# Dynamics operation counts for {data['robot']} (Mu / Ad)", "",
           "Symbolic: geometric parameters taken at run time (inertial data as in the robot file); "
           "numeric: every parameter baked in.", "",
           markdown_table(("kernel", "symbolic", "numeric"), rows), "", "## Published figures", ""]
    ours = data["kernels"]
    lit = []
    for entry in data["literature"]:
        mine = ours[entry["kernel"]]["numeric"]
        comparable = "error" not in mine and mine["flops"] > 0 and data["dof"] == 6
        verdict = "—" if not comparable else (
            "kinegen lower" if mine["flops"] < entry["mul"] + entry["add"] else "kinegen higher")
        lit.append([entry["what"], entry["kernel"], f"{entry['mul']} / {entry['add']}", cell(mine), verdict])
    out.append(markdown_table(("published", "kernel", "Mu / Ad", "kinegen numeric", "Mu+Ad"), lit))
    errors = sorted({c["error"] for v in ours.values() for c in v.values() if "error" in c})
    out += ["", *errors] if errors else []
    out += ["", *(NOTES[k] for k in NOTES if k in ours)]
    split = data.get("rnea_base_split")
    if split:
        out += ["", f"rnea_base (numeric): {split['by_parameters']} of its {split['mul']} Mu multiply one of the "
                    f"{split['parameters']} base parameters (each link's force and moment are linear in its own); the "
                    f"other {split['mul'] - split['by_parameters']} do not involve the inertial data (the motion "
                    "recursion and the force transformations)."]
    return "\n".join(out) + "\n"


def to_json(data: dict) -> str:
    return json.dumps(data, indent=2, sort_keys=True)
