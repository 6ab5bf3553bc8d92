"""The vocabulary of virtual-sliding patterns (B, S) of Section III-B, eqs. (25) to (28).

A pattern gives every contact a code:

- 0: the contact does not virtually slide (b_i = 0); it transmits its normal force only (eq. 30).
  Contacts in actual sliding (d_i = 1) always have code 0.
- 1 .. 2p: it virtually slides in sector c of its tangent plane, cut by p sign lines at angles
  k pi / p from t1 (eq. 26 for the paper's p = 2: the quadrants of t1 and t2). ``sector_signs(p)
  [c - 1]`` is the sector's sign vector s_i, one sign per line; friction opposes it (eq. 29).
- FREE (-1), only in relaxations: the contact keeps its whole friction cone (reference [10]).

A relaxation may also give a contact a frozenset of codes: every friction one of them allows
(the hull of their sectors). :func:`code_bits` and :func:`code_set` turn codes into bits and back.
"""

from __future__ import annotations

import numpy as np

FREE = -1  # pattern code of a contact whose whole friction cone is kept


def sector_signs(p: int) -> tuple:
    """Sign vectors of the 2p open sectors cut by p lines through the origin of a tangent plane,
    at angles k pi / p from t1. For p = 2 the four quadrants (+,+), (+,-), (-,+), (-,-)."""
    if p == 2:
        return ((1, 1), (1, -1), (-1, 1), (-1, -1))
    out = []
    for c in range(2 * p):
        th = np.pi / 2 + (c + 0.5) * np.pi / p  # sector midpoints; boundaries at pi/2 + k pi/p
        out.append(tuple(int(np.sign(np.cos(th - k * np.pi / p))) for k in range(p)))
    return tuple(out)


#: The paper's quadrant codes (p = 2): code -> (s_i1, s_i2) of eq. (26).
QUADRANTS = dict(enumerate(sector_signs(2), start=1))


def _sign_text(signs) -> str:
    return "".join("+" if s > 0 else "-" for s in signs)


def code_words(code: int, line_count: int = 2) -> str:
    """One sliding code in words: '+t1 -t2' for the paper's quadrants, else 'sector c of 2p'."""
    if line_count == 2:
        s1, s2 = _sign_text(QUADRANTS[code])
        return f"{s1}t1 {s2}t2"
    return f"sector {code} of {2 * line_count}"


def describe(model, pattern) -> str:
    """A pattern in words: which contacts virtually slide, and in which sign quadrant (or sector).
    ``model`` is the pattern's contact model (its names and number of sign lines)."""
    parts = [f"{model.names[i]} ({code_words(code, model.line_count)})" for i, code in enumerate(pattern) if code]
    if not parts:
        return "no virtual sliding"
    return "virtual sliding at " + ", ".join(parts)


def pattern_text(pattern, model=None) -> str:
    """Compact form for tables: one token per contact, 0 or the signs (e.g. '0 +- ++ 0'), or the
    sector number (e.g. 's7') with more than two sign lines."""
    paper = model is None or model.line_count == 2
    return " ".join("0" if not code else _sign_text(QUADRANTS[code]) if paper else f"s{code}" for code in pattern)


def code_bits(codes) -> np.ndarray:
    """Bit c set for code c (codes 0 .. 2p), elementwise."""
    return np.left_shift(1, np.asarray(codes).astype(np.int64))


_CODE_SETS: dict = {}


def code_set(bits: int):
    """The code whose bit is the only one set in ``bits``, or the frozenset of those set
    (remembered)."""
    if bits not in _CODE_SETS:
        codes = [c for c in range(bits.bit_length()) if bits >> c & 1]
        _CODE_SETS[bits] = codes[0] if len(codes) == 1 else frozenset(codes)
    return _CODE_SETS[bits]
