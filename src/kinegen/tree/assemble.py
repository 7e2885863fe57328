"""Joints given URDF-style (placement in the parent's link frame, unit axis, body in the link frame)
as a tree of axis frames: F_k = C_k R_k with R_k e_z = axis_k (:func:`kinegen.model.general.axis_frame`),
placement R_λ(k)ᵀ P_k R_k, body R_kᵀ (I, c), tips R_bᵀ X, exactly as serial URDF chains are converted
(:func:`kinegen.model.general.to_joints`), with λ(k) in place of k − 1. Shared by the URDF and TOML readers."""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..model.general import Body, axis_frame, clean
from .model import TreeFrame, TreeJoint


@dataclass(frozen=True)
class LinkJoint:
    """Joint k in URDF terms: its parent body (0: the base), placement P_k (4x4) in the parent's link
    frame, unit axis, the body it moves (in its link frame C_k) and limits."""
    name: str
    type: str
    parent: int
    placement: sp.Matrix
    axis: tuple
    body: Body
    limits: tuple | None = None


def _rot(R: sp.Matrix) -> sp.Matrix:
    m = sp.eye(4)
    m[:3, :3] = R
    return m


def _clean_body(b: Body) -> Body:
    return Body(clean(b.mass), b.com.applyfunc(clean), b.inertia.applyfunc(clean))


def assemble(joints: list[LinkJoint], base: Body, tips: list[tuple[str, int, sp.Matrix, bool]]
             ) -> tuple[tuple[TreeJoint, ...], Body, tuple[TreeFrame, ...]]:
    """Tree joints in axis frames, the base body and the tips ((name, body, X in its link frame, leaf))."""
    axes = [sp.eye(3)]
    out = []
    for j in joints:
        R = axis_frame(j.axis)
        axes.append(R)
        placement = (_rot(axes[j.parent].T) * j.placement * _rot(R)).applyfunc(clean)
        out.append(TreeJoint(j.name, j.type, j.parent, sp.ImmutableMatrix(placement),
                             _clean_body(j.body.moved(_rot(R.T))), j.limits))
    frames = tuple(TreeFrame(n, b, sp.ImmutableMatrix((_rot(axes[b].T) * X).applyfunc(clean)), leaf)
                   for n, b, X, leaf in tips)
    return tuple(out), _clean_body(base), frames
