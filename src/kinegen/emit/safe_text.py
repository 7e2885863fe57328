"""Text that may be printed into generated source, and the only ways to make it.

Robot files are untrusted, and their free text (descriptions, URDF robot names, notes) ends up in
the comment headers of generated C and Python. The templates print only :class:`Safe` strings,
numbers and the string literals written in the templates themselves (``render.environment``
enforces it for every ``{{ … }}``); a ``Safe`` string comes from one of:

- :func:`identifier`: a validated C/Python identifier (robot, kernel and argument names);
- :func:`code`: source text that kinegen's printers produced from the IR;
- :func:`c_comment`, :func:`py_comment`, :func:`py_docstring`: any text, made inert for that place.

Comment text keeps letters, digits, punctuation and symbols (UTF-8) and writes every other
character as ``<U+XXXX>``, so no line break of any kind (``\\n``, ``\\r``, ``\\x0b``, ``\\x0c``, U+0085, U+2028, U+2029), NUL, escape or bidi
override reaches the file. On top of that: in C, ``*/`` and ``/*`` are split, and backslashes and ``??``
(trigraphs: ``??/`` is a backslash under ``-std=c99``) are written as code points, so no comment
ends early and no line is spliced; in Python, ``coding:``/``coding=`` are split so that a comment in
the first two lines cannot declare an encoding; in docstrings, quotes and backslashes are escaped.
"""
from __future__ import annotations

import re
import unicodedata

__all__ = ["Safe", "UnsafeTextError", "c_comment", "code", "identifier", "printable", "py_comment", "py_docstring"]

MAX_COMMENT = 2000  # characters of user text kept per line; the rest is cut with a note


class Safe(str):
    """A string kinegen has made safe to print in generated source."""

    __slots__ = ()


class UnsafeTextError(TypeError):
    """A template was asked to print a value that is not :class:`Safe` (a kinegen bug, not user error)."""


_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_CODE_FORBIDDEN = re.compile(r"[\x00-\x1f\x7f\"'#\\`]|/\*|\*/|//|\?\?")


def identifier(name: str) -> Safe:
    """``name`` if it is an ASCII identifier, else UnsafeTextError."""
    if not isinstance(name, str) or not _IDENTIFIER.match(name):
        raise UnsafeTextError(f"not an identifier: {name!r}")
    return Safe(name)


def code(text: str) -> Safe:
    """Printer output (one expression or declaration): no comment, quote, line break or escape in it."""
    if not isinstance(text, str) or _CODE_FORBIDDEN.search(text) or not text.isascii():
        raise UnsafeTextError(f"printer output holds characters that do not belong in an expression: {text!r}")
    return Safe(text)


def _printable(text: object, extra: str = "") -> str:
    """Letters, marks, digits, punctuation, symbols and the ASCII space kept (except the characters in
    ``extra``); controls, format characters (bidi overrides), separators, surrogates, private-use and
    unassigned code points as <U+XXXX>."""
    s = str(text)
    cut = ""
    if len(s) > MAX_COMMENT:
        s, cut = s[:MAX_COMMENT], f" <{len(str(text)) - MAX_COMMENT} more characters cut>"
    out = []
    for ch in s:
        if (ch == " " or unicodedata.category(ch)[0] in "LMNPS") and ch not in extra:
            out.append(ch)
        else:
            out.append(f"<U+{ord(ch):04X}>")
    return "".join(out) + cut


def _split(text: str, pairs: tuple[tuple[str, str], ...]) -> str:
    """Replace each pattern until none is left (a replacement may create a new one next to it)."""
    changed = True
    while changed:
        changed = False
        for bad, good in pairs:
            if bad in text:
                text, changed = text.replace(bad, good), True
    return text


def c_comment(text: object) -> Safe:
    """One line of a C block comment: cannot end the comment, splice lines or hold a trigraph."""
    s = _printable(text, extra="\\")
    s = _split(s, (("*/", "* /"), ("/*", "/ *"), ("??", "?<U+003F>")))
    return Safe(s)


_CODING = re.compile(r"(coding)([:=])", re.IGNORECASE)


def py_comment(text: object) -> Safe:
    """One line of a Python ``#`` comment: no line break, no encoding declaration."""
    s = _printable(text)
    s = _CODING.sub(r"\1 \2", s)
    return Safe(s)


def py_docstring(text: object) -> Safe:
    """Text inside a triple-quoted docstring: no quote or backslash that could end or escape it."""
    s = _printable(text, extra="\\\"")
    return Safe(_CODING.sub(r"\1 \2", s))


def printable(text: object) -> str:
    """Free text for a terminal or a report: controls, escapes (ANSI/OSC sequences) and separators
    written as <U+XXXX>, so a robot file cannot drive the user's terminal."""
    return _printable(text)
