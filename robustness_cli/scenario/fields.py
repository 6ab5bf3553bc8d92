"""Validators of single fields: each checks one value at a path and reports through the document.

Every validator takes the :class:`~.document.Document` and the value's path first, returns the
value in its checked form (floats, numpy arrays) and raises InputError (``doc.error``) otherwise.
Every number passes :func:`in_range` with the range of its kind of quantity (limits.py): the
kinds of scenario/spec.py's tables name it (``spec.Number(..., quantity=limits.MASS)``).
"""

from __future__ import annotations

import difflib
import math

import numpy as np

from .. import limits, tolerances


def did_you_mean(word, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def kind(v) -> str:
    """What a value is, for messages: "a number", "the text 'abc'", "a list" ..."""
    if v is None:
        return "nothing"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    if isinstance(v, str):
        return f"the text {v!r}"
    if isinstance(v, list):
        return "a list"
    if isinstance(v, dict):
        return "a mapping"
    return type(v).__name__


def keys(doc, path, mapping, allowed) -> None:
    """Every key of ``mapping`` is one of ``allowed`` (with a suggestion when one is close)."""
    for k in mapping:
        if k not in allowed:
            doc.error(list(path) + [k], "unknown key" + did_you_mean(k, allowed))


def mapping(doc, path, value) -> dict:
    if not isinstance(value, dict):
        doc.error(path, f"expected a mapping, got {kind(value)}")
    return value


def number(doc, path, v, minimum=None, strict=False, quantity=limits.NUMBER) -> float:
    """A finite number, at least (or with ``strict`` greater than) ``minimum``, in the range of
    its kind of ``quantity`` (limits.py)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        doc.error(path, f"expected a number, got {kind(v)}")
    zero = not (strict and minimum is not None and minimum >= 0)
    try:
        v = float(v)
    except OverflowError:  # a Python int beyond float64
        doc.error(path, f"{quantity.what} must be {quantity.text(zero)}, got a whole number of about "
                  f"{int(v.bit_length() * 0.30103)} digits")
    if not math.isfinite(v):
        doc.error(path, "must be a finite number")
    if minimum is not None and (v < minimum or (strict and v == minimum)):
        doc.error(path, f"must be {'greater than' if strict else 'at least'} {minimum:g}, got {v:g}")
    in_range(doc, path, v, quantity, zero)
    return v


def in_range(doc, path, v: float, quantity: limits.Range, zero: bool = True) -> float:
    """The one range check of every number: 0, or a magnitude within its kind's range."""
    if not quantity.holds(v):
        doc.error(path, f"{quantity.what} must be {quantity.text(zero)}, got {v:.6g}")
    return v


def _count(v) -> str:
    return str(v) if v.bit_length() < 100 else f"about 10^{int(v.bit_length() * 0.30103)}"


def whole(doc, path, v, minimum: int, maximum: int | None = None) -> int:
    """A whole number of at least ``minimum`` and at most ``maximum`` (a limit of limits.py)."""
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        doc.error(path, f"expected a whole number of at least {minimum}, got {kind(v)}")
    if maximum is not None and v > maximum:
        doc.error(path, f"must be at most {maximum}, got {_count(v)}")
    return v


def at_most(doc, path, items, maximum: int, what: str) -> None:
    """A list of ``what`` holds at most ``maximum`` of them (a limit of limits.py)."""
    if isinstance(items, list) and len(items) > maximum:
        doc.error(path, f"at most {maximum} {what}, got {len(items)}")


def boolean(doc, path, v) -> bool:
    if not isinstance(v, bool):
        doc.error(path, f"expected true or false, got {kind(v)}")
    return v


def name(doc, path, v, what: str) -> str:
    """A non-empty name; ``what`` says what needs it, for the message when it is missing."""
    if not isinstance(v, str) or not v.strip():
        doc.error(path, f"missing (every {what} needs a name)" if v is None else f"expected a name, got {kind(v)}")
    return v


def vector(doc, path, v, n=3, nonzero=False, quantity=limits.NUMBER) -> np.ndarray:
    if not isinstance(v, list) or len(v) != n:
        doc.error(path, f"expected a list of {n} numbers, got {kind(v)}"
                  + (f" of length {len(v)}" if isinstance(v, list) else ""))
    out = np.array([number(doc, list(path) + [i], x, quantity=quantity) for i, x in enumerate(v)])
    if nonzero and np.linalg.norm(out) < tolerances.ZERO_LENGTH:
        doc.error(path, "must not be the zero vector")
    return out


def matrix(doc, path, v, rows=None, cols=None) -> np.ndarray:
    if not isinstance(v, list) or not v or (rows is not None and len(v) != rows):
        doc.error(path, f"expected a matrix of {rows or 'some'} rows, got {kind(v)}")
    width = cols
    out = []
    for i, row in enumerate(v):
        if not isinstance(row, list):
            doc.error(list(path) + [i], f"expected a row (a list of numbers), got {kind(row)}")
        if width is None:
            width = len(row)
        out.append(vector(doc, list(path) + [i], row, width))
    return np.array(out)


def choice(doc, path, v, options):
    if v not in options:
        doc.error(path, f"expected one of {', '.join(options)}, got {kind(v)}"
                  + (did_you_mean(v, options) if isinstance(v, str) else ""))
    return v


def points(doc, path, v) -> list:
    """A list of 3-D points (lengths)."""
    if not isinstance(v, list):
        doc.error(path, f"expected a list of points, got {kind(v)}")
    return [vector(doc, list(path) + [j], p, quantity=limits.LENGTH) for j, p in enumerate(v)]


def spd(doc, path, r) -> np.ndarray:
    """A symmetric positive definite scaling matrix, symmetrized."""
    if np.max(np.abs(r - r.T)) > tolerances.SYMMETRY * max(1.0, np.max(np.abs(r))):
        doc.error(path, "scaling matrix must be symmetric")
    w = np.linalg.eigvalsh(0.5 * (r + r.T))
    if w[0] <= tolerances.SPD_MIN_RATIO * max(w[-1], 0.0) or w[0] <= 0:
        doc.error(path, f"scaling matrix must be positive definite (smallest eigenvalue {w[0]:.3g})")
    return 0.5 * (r + r.T)
