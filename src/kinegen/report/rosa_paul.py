"""Rosa & Paul's operation-count tables (seed 000, Section 6, Tables 1-3), counted by kinegen.

Every number here is counted on kernels (generic chains for Methods I and II, the robot itself for
the customized and emitted columns); the only numbers typed in are the paper's few stated figures,
which the report checks.
"""
from __future__ import annotations

import dataclasses
import json

from ..derive import rosa_paul as rp
from ..kind import kind_of
from ..model import Robot
from ..model.types import Point
from ..opcount import count_kernel
from .tables import markdown_table

# Figures stated in the text of the paper (its tables were lost in the extraction).
STATED = {
    "star_II": ("Q* of a revolute, Method II (Section 6.2)", (12, 6)),
    "star_I": ("Q* of a revolute by three 4x4 matrices (Section 6.2)", (128, 96)),
    "star_rate": ("Qdot* (Section 6.3)", (6, 3)),
    "velocity_ratio": ("velocity Mu, Method II / Method I, six revolutes, one point per link (Table 3)", 1 / 9),
    "renaud": ("T_N: 3B slightly better than 3A, 3C only slightly better than 3B (Section 6.1)", None),
    "accel_I": ("acceleration per link, Method I (Section 6.3)", (160, 144)),
    "accel_II": ("acceleration per link, Method II (Section 6.3)", (30, 24)),
    "factor": ("Method II reduces the computation by a factor of five or six (conclusion)", (5, 6)),
}

PROVENANCE = ("The paper's Tables 1-3 did not survive the text extraction of the seed: every table cell "
              "below is kinegen's count of the computation the paper describes (no cell is the paper's "
              "number). The paper's own numbers, where its text states one, are given beside kinegen's "
              "in 'Figures stated in the text'.")

CASE_TEXT = {"1": "dense 4x4 products (Eq. 91 as written)", "2": "fourth row [0 0 0 1] exploited",
             "3A": "also A31 = 0, left to right", "3B": "split in halves (Renaud)", "3C": "split in pairs",
             "3D": "right to left"}


def with_com_points(robot: Robot) -> Robot:
    """The robot with one point of interest per link, at its centre of mass."""
    points = tuple(Point(f"com{j.index}", j.index, j.inertia.com) for j in robot.joints)
    return dataclasses.replace(robot, points=points)


def compute(robot: Robot, numeric: bool = False) -> dict:
    """All numbers of the report as plain data (JSON-ready)."""
    derive = kind_of(robot).derive
    n = robot.dof
    rev = rp.GenericChain(("R",) * n, (0,) * n)
    table1 = {}
    lengths = list(range(2, 10))
    for case in rp.CASES:
        chains = [rp.GenericChain(("R",) * m, (0,) * m) for m in lengths]
        entry = {"what": CASE_TEXT[case]}
        for target in ("all", "last"):
            if case == "3D" and target == "all":
                entry[target] = None
                continue
            counts = [rp.position_case(c, case, target) for c in chains]
            here = rp.position_case(rev, case, target)
            entry[target] = {"mul": here.mul, "add": here.add,
                             "mul_formula": _poly(lengths, [x.mul for x in counts]),
                             "add_formula": _poly(lengths, [x.add for x in counts])}
        table1[case] = entry
    chains = rp.sample_chains()
    counts = {m: [rp.method_counts(c, m) for c in chains] for m in rp.METHODS}
    table2 = {}
    for m in rp.METHODS:
        for phase in rp.PHASES:
            for op in ("mul", "add"):
                coeffs = rp.fit_formula(chains, [getattr(x[phase], op) for x in counts[m]])
                table2[f"{op}_{phase}_{m}"] = {"coefficients": coeffs, "text": rp.formula_text(coeffs)}
    table3_chain = rp.GenericChain(tuple(j.type for j in robot.joints), (1,) * n)
    t3 = {m: rp.method_counts(table3_chain, m) for m in rp.METHODS}
    custom = rp.robot_phase_counts(robot, numeric, cse=True)
    com_robot = with_com_points(robot)
    emitted = {phase: count_kernel(derive(com_robot, q, numeric))
               for phase, q in zip(rp.PHASES, ("points", "point_velocities", "point_accelerations"))}
    # Table 3 in both kinds, named: incremental (what each phase adds) and cumulative (the state up to
    # that phase). The emitted kernels are cumulative by nature; their increments are differences.
    previous = {"P": None, "V": "P", "A": "V"}
    emitted_inc = {ph: emitted[ph].asdict() if previous[ph] is None else
                   _minus_dict(emitted[ph].asdict(), emitted[previous[ph]].asdict()) for ph in rp.PHASES}
    table3 = {phase: {"I": t3["I"][phase].asdict(), "II": t3["II"][phase].asdict(),
                      "customized": custom[phase].asdict(), "emitted": emitted_inc[phase]}
              for phase in rp.PHASES}
    cumulative = {}
    for i, phase in enumerate(rp.PHASES):
        cumulative[phase] = {k: _sum_dicts([table3[ph][k] for ph in rp.PHASES[:i + 1]]) for k in ("I", "II", "customized")}
        cumulative[phase]["emitted"] = emitted[phase].asdict()
    totals = cumulative[rp.PHASES[-1]]
    return {"robot": robot.name, "dof": n, "joint_types": "".join(j.type for j in robot.joints),
            "numeric": numeric, "provenance": PROVENANCE, "table1": table1, "table2": table2,
            "table3": table3, "table3_cumulative": cumulative, "table3_totals": totals,
            "stated": _stated(table2, t3, robot)}


def _minus_dict(a: dict, b: dict) -> dict:
    out = {k: a[k] - b[k] for k in a if k != "flops"}
    out["flops"] = out["mul"] + out["add"]
    return out


def _sum_dicts(items: list[dict]) -> dict:
    out = {k: sum(d[k] for d in items) for k in items[0] if k != "flops"}
    out["flops"] = out["mul"] + out["add"]
    return out


def _poly(ns: list[int], values: list[int]) -> str:
    """a N + b fitted exactly on chains of several lengths, separately for even and odd N if need be."""
    def line(xs, ys):
        a = (ys[-1] - ys[0]) // (xs[-1] - xs[0])
        b = ys[0] - a * xs[0]
        if any(a * x + b != y for x, y in zip(xs, ys)):
            return None
        return f"{a} N {'−' if b < 0 else '+'} {abs(b)}" if b else f"{a} N"
    whole = line(ns, values)
    if whole:
        return whole
    even = line(ns[0::2], values[0::2]) if ns[0] % 2 == 0 else line(ns[1::2], values[1::2])
    odd = line(ns[1::2], values[1::2]) if ns[0] % 2 == 0 else line(ns[0::2], values[0::2])
    return f"even N: {even}; odd N: {odd}" if even and odd else "not linear in N"


def _stated(table2: dict, t3: dict, robot: Robot) -> list[dict]:
    rows = []
    star_ii, star_i = rp.star_matrix_count("II"), rp.star_matrix_count("I")
    rows.append(_row("star_II", (star_ii.mul, star_ii.add),
                     "The dual vector of T Q T^-1 is the joint axis z_(k-1), already a column of "
                     "T_(k-1), so only t = p x z costs arithmetic (6 Mu + 3 Ad). 12 Mu + 6 Ad is what "
                     "computing the dual vector as well (by another cross product of columns) costs; "
                     "orthonormality makes that unnecessary."))
    rows.append(_row("star_I", (star_i.mul, star_i.add), "Two dense 4x4 products, as the text says."))
    dual, full = rp.star_rate_count("dual"), rp.star_rate_count("full")
    rows.append(_row("star_rate", (dual.mul, dual.add),
                     f"The text's count is the dual vector omega_(k-1) x w_k; the whole matrix, with its "
                     f"translation column omega x t - w x d, takes {full.mul} Mu + {full.add} Ad."))
    ratio = t3["II"]["V"].mul / t3["I"]["V"].mul
    last = {c: rp.position_case(rp.GenericChain(("R",) * 6, (0,) * 6), c, "last").flops for c in ("3A", "3B", "3C")}
    rows.append({"claim": STATED["renaud"][0], "paper": "3A > 3B > 3C, nearly equal",
                 "kinegen": f"Mu+Ad for T_6: 3A {last['3A']}, 3B {last['3B']}, 3C {last['3C']}",
                 "agrees": last["3A"] > last["3B"] > last["3C"] and last["3A"] - last["3C"] < 0.05 * last["3A"],
                 "why": "Counted for T_N alone; with every T_k the splits cost more than 3A (see Table 1)."})
    # the paper's own Q* (12 Mu) for every revolute Q* Method II computes (a grounded joint's is constant)
    stars = sum(1 for i, t in enumerate(robot.joints) if t.type == "R" and i > 0)
    paper_star = STATED["star_II"][1][0]
    with_paper_star = t3["II"]["V"].mul + stars * (paper_star - star_ii.mul)
    rows.append({"claim": STATED["velocity_ratio"][0], "paper": "about 1/9",
                 "kinegen": f"{t3['II']['V'].mul}/{t3['I']['V'].mul} = 1/{1 / ratio:.1f}",
                 "agrees": abs(1 / ratio - 9) < 1.0,
                 "why": (f"Counted on this robot's joints, one point per link, with the {star_ii.mul}-Mu Q* "
                         f"kinegen counts. With the paper's {paper_star}-Mu Q* for the {stars} non-grounded "
                         f"revolutes the ratio is {with_paper_star}/{t3['I']['V'].mul} = "
                         f"1/{t3['I']['V'].mul / with_paper_star:.1f}: the 1/9 holds only with the 6-Mu Q*.")})
    mul = lambda m, phases: sum(t3[m][p].mul for p in phases)
    overall = mul("I", rp.PHASES) / mul("II", rp.PHASES)
    motion = mul("I", ("V", "A")) / mul("II", ("V", "A"))
    rows.append({"claim": STATED["factor"][0], "paper": "5 to 6",
                 "kinegen": f"Mu I/II: {overall:.1f} overall (P+V+A), {motion:.1f} for velocity plus acceleration",
                 "agrees": 5 <= round(motion) <= 6,
                 "why": (f"Multiplications of Table 3 (this robot, one point per link). The factor of five or six "
                         f"holds for velocity plus acceleration ({motion:.1f}); with the position phase, where "
                         f"Method II saves least, it is {overall:.1f}.")})
    for key, method in (("accel_I", "I"), ("accel_II", "II")):
        mul = table2[f"mul_A_{method}"]["coefficients"]["N"]
        add = table2[f"add_A_{method}"]["coefficients"]["N"]
        rows.append(_row(key, (mul, add), "Coefficients of N in the fitted acceleration formulas."))
    return rows


def _row(key: str, counted: tuple[int, int], why: str) -> dict:
    claim, paper = STATED[key]
    agrees = tuple(counted) == tuple(paper)
    diff = "" if agrees else (f" kinegen differs by {counted[0] - paper[0]:+d} Mu, {counted[1] - paper[1]:+d} Ad.")
    return {"claim": claim, "paper": f"{paper[0]} Mu + {paper[1]} Ad",
            "kinegen": f"{counted[0]} Mu + {counted[1]} Ad", "agrees": agrees, "why": why + diff}


def markdown(data: dict) -> str:
    n = data["dof"]
    out = [f"# Rosa & Paul operation counts, counted by kinegen, for {data['robot']} ({n} joints, "
           f"{data['joint_types']})", "", f"**{data['provenance']}**", "",
           "Methods I and II are counted on generic chains: matrix entries are independent symbols except "
           "the structural zeros and ones of each case, and nothing is shared that the method does not share "
           "(no common-subexpression elimination). Mu = multiplications, Ad = additions.", "",
           f"## Table 1: position (counted at N = {n}; formulas fitted on N = 2..9)", "",
           "All T_k: every link transform T_1 … T_N, which the velocity and acceleration phases need; "
           "T_N only: the end pose. Splitting the chain (3B, 3C) pays only for T_N: every intermediate "
           "T_k then costs one more general product.", ""]
    fmt = lambda e: ("—", "—", "—") if e is None else (f"{e['mul']} / {e['add']}", e["mul_formula"], e["add_formula"])
    rows = [[c, v["what"], *fmt(v["all"]), *fmt(v["last"])] for c, v in data["table1"].items()]
    out += [markdown_table(("case", "what", "all T_k Mu/Ad", "Mu(N)", "Ad(N)", "T_N only Mu/Ad", "Mu(N)",
                            "Ad(N)"), rows), ""]
    out += ["## Table 2: incremental counts for all points of interest", "",
            "Fitted exactly (integer coefficients, verified on every sample) on 40 random chains of 2..6 "
            "R/P joints with joint 2 revolute and 0-2 points per link. N: links; Σn_k: points of interest; "
            "PNC: non-grounded prismatic joints; δGR = 1 for a revolute grounded joint; n_1: points on link 1. "
            "The paper's formulas use N, n_k, PNC, δGR only; the n_1 terms are what counting finds in "
            "addition (T_1 = A_1 and, for a grounded revolute, omega_1 = (0, 0, qd_1) are sparse). "
            "When joint 2 is prismatic too, kinegen's counts are lower than these formulas.", ""]
    t2 = data["table2"]
    rows = [[p, t2[f"mul_{p}_I"]["text"], t2[f"add_{p}_I"]["text"], t2[f"mul_{p}_II"]["text"], t2[f"add_{p}_II"]["text"]]
            for p in rp.PHASES]
    out += [markdown_table(("state", "Mu (I)", "Ad (I)", "Mu (II)", "Ad (II)"), rows), "",
            "Total = P + δV·V + δA·A (δV, δA = 1 when velocities, accelerations are wanted).", ""]
    out += [f"## Table 3: {n} joints ({data['joint_types']}), one point of interest per link", "",
            "Customized: this robot's own kinematics (zeros and ones of its table, parallel-axis angle sums, "
            "common subexpressions), each link's centre of mass as its point, phases fused. Emitted: the "
            "standalone kernels kinegen generates for the same points (`points`, `point_velocities`, "
            "`point_accelerations`), each counted whole (cumulative by nature; their increments are the "
            "differences of those counts). Every column of a table is of one kind: first what each phase "
            "adds (incremental), then the state up to that phase (cumulative); the last row is the total.", ""]
    keys = ("I", "II", "customized", "emitted")
    heads = ("Method I Mu/Ad", "Method II Mu/Ad", "customized Mu/Ad", "emitted Mu/Ad")
    cell = lambda c: f"{c['mul']} / {c['add']}"
    t3, cum = data["table3"], data["table3_cumulative"]
    rows = [[p] + [cell(t3[p][k]) for k in keys] for p in rp.PHASES]
    rows.append(["total"] + [cell(data["table3_totals"][k]) for k in keys])
    out += ["### Incremental (what each phase adds)", "", markdown_table(("state",) + heads, rows), ""]
    rows = [[p] + [cell(cum[p][k]) for k in keys] for p in rp.PHASES]
    out += ["### Cumulative (position up to this state)", "", markdown_table(("state",) + heads, rows), ""]
    out += ["## Figures stated in the text", ""]
    rows = [[r["claim"], r["paper"], r["kinegen"], "yes" if r["agrees"] else "no", r["why"]] for r in data["stated"]]
    out += [markdown_table(("claim", "paper", "kinegen", "agrees", "why"), rows)]
    return "\n".join(out) + "\n"


def to_json(data: dict) -> str:
    return json.dumps(data, indent=2, sort_keys=True)
