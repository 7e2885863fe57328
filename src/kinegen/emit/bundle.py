"""A bundle: the C source, header, cffi declarations and NumPy module of a list of kernels.

Rendering knows kernels and targets only, never robots: a robot kind hands over the prefix, the
header lines (free text, made inert by the templates' comment filters), the kernels and an
optional C template for solvers that call them.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field

from ..ir import Kernel
from ..opcount import count_kernel
from .render import render, view
from .safe_text import Safe, identifier


@dataclass(frozen=True)
class KernelInfo:
    """What the runtime needs to wrap one compiled or NumPy kernel: named inputs and outputs with
    their shapes, and the operation count."""
    name: str
    cname: str
    inputs: list[tuple[str, list[int]]]
    outputs: list[tuple[str, list[int]]]
    ops: dict[str, int]


@dataclass(frozen=True)
class Bundle:
    robot: str
    numeric: bool
    files: dict[str, str]
    kernels: list[KernelInfo]
    cdef: str
    param_names: list[str] = field(default_factory=list)

    @property
    def c_source(self) -> str:
        return self.files[f"{self.robot}.c"]

    @property
    def numpy_source(self) -> str:
        return self.files[f"{self.robot}_numpy.py"]

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "Bundle":
        kernels = [KernelInfo(**{**k, "inputs": [tuple(x) for x in k["inputs"]],
                                 "outputs": [tuple(x) for x in k["outputs"]]}) for k in data["kernels"]]
        return cls(**{**data, "kernels": kernels})


def render_bundle(name: str, head: list[str], kernels: list[Kernel], numeric: bool = True,
                  param_names: list[str] | None = None, dof: int = 0, c_extra: str | None = None) -> Bundle:
    """C source, header, cffi cdef and NumPy module of a list of kernels, prefixed ``name``.

    ``c_extra`` names a C template appended after the kernels (solvers that call them); it is
    rendered with ``p`` = the prefix and ``mode`` = "c" (definitions), "h" or "cdef" (declarations).
    """
    cviews = [view(k, name, "c") for k in kernels]
    pviews = [view(k, name, "numpy") for k in kernels]
    guard = identifier(f"KINEGEN_{name.upper()}_H")
    extra = {m: Safe(render(c_extra, p=identifier(name), mode=m)) if c_extra else Safe("") for m in ("c", "h", "cdef")}
    files = {
        f"{name}.c": render("c/kernels.c.j2", header=head, kernels=cviews) + extra["c"],
        f"{name}.h": render("c/kernels.h.j2", header=head, kernels=cviews, cdef=False, guard=guard,
                            extra=extra["h"]),
        f"{name}_numpy.py": render("numpy/kernels.py.j2", header=head, kernels=pviews, robot=identifier(name), dof=dof),
    }
    cdef = render("c/kernels.h.j2", header=head, kernels=cviews, cdef=True, guard=guard, extra=extra["cdef"])
    infos = [KernelInfo(k.name, f"{name}_{k.name}",
                        [(t.name, list(t.shape)) for t in k.inputs],
                        [(t.name, list(t.shape)) for t in k.outputs],
                        count_kernel(k).asdict()) for k in kernels]
    return Bundle(name, numeric, files, infos, cdef, list(param_names or []))
