"""One exception hierarchy for everything kinegen raises on purpose."""
from __future__ import annotations


class KinegenError(Exception):
    """Base class of all kinegen errors."""


class ModelError(KinegenError, ValueError):
    """A robot file is malformed: names the file, the joint, the field, the value and what was expected."""

    def __init__(self, message: str, *, source: str | None = None, joint: int | None = None,
                 field: str | None = None, value: object = None, expected: str | None = None):
        self.source, self.joint, self.field, self.value, self.expected = source, joint, field, value, expected
        where = []
        if source:
            where.append(str(source))
        if joint is not None:
            where.append(f"joint {joint}")
        if field:
            where.append(f"field '{field}'")
        text = ": ".join([", ".join(where), message]) if where else message
        if value is not None:
            text += f" (got {value!r})"
        if expected:
            text += f"; expected {expected}"
        super().__init__(text)


class ShapeError(KinegenError, ValueError):
    """An array passed to a kernel has the wrong shape."""


class BuildError(KinegenError, RuntimeError):
    """Compiling or loading generated C failed (no compiler, compile error, unloadable module)."""


class SingularError(KinegenError, ArithmeticError):
    """A computation met a singular configuration or matrix."""


class PoseError(KinegenError, ValueError):
    """A pose argument is not a finite rigid transform of the expected shape."""


class UnreachableError(KinegenError, ValueError):
    """A requested pose is out of reach."""


class UnknownQuantityError(KinegenError, KeyError):
    """A kernel name that kinegen does not derive for this robot."""

    def __str__(self) -> str:  # KeyError quotes its argument; keep the message readable
        return str(self.args[0]) if self.args else ""


class InputTypeError(KinegenError, TypeError, ValueError):
    """An array passed to a kernel holds no real numbers (complex, text, bytes, dates, objects, bools).

    Also a ``ValueError``, as wrong inputs were before this class existed (``except ValueError``
    keeps catching them)."""


class IdentificationError(KinegenError, ValueError):
    """Identification data or an excitation that cannot give an estimate (wrong columns, NaN rows, too
    few samples for the rank, a rank-deficient excitation): says which and what was expected."""
