"""patterns.py: pattern codes, sector signs, pattern words and text, code bits."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import load_paper, model_of

from robustness_cli import patterns
from robustness_cli.patterns import FREE, QUADRANTS, code_bits, code_set, sector_signs


def test_signs_text_and_words():
    m = model_of(load_paper("push-two-fingers"))
    assert m.signs(0) == (0, 0)
    assert [m.signs(c) for c in (1, 2, 3, 4)] == [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    assert patterns.pattern_text((0, 1, 2, 3, 4)) == "0 ++ +- -+ --"
    assert patterns.describe(m, (0,) * m.size) == "no virtual sliding"
    p = [0] * m.size
    p[m.names.index("finger-left")] = 2
    words = patterns.describe(m, p)
    assert "finger-left (+t1 -t2)" in words and "finger-right" not in words


@pytest.mark.parametrize("p", [2, 3, 4, 6])
def test_sectors_are_the_sign_vectors_of_p_lines(p):
    signs = sector_signs(p)
    assert len(set(signs)) == 2 * p
    lines = np.array([[np.cos(k * np.pi / p), np.sin(k * np.pi / p)] for k in range(p)])
    seen = set()
    for th in np.linspace(0.01, 2 * np.pi, 997, endpoint=False):
        v = np.array([np.cos(th), np.sin(th)])
        s = tuple(int(x) for x in np.sign(lines @ v))
        if 0 not in s:
            seen.add(s)
    assert seen == set(signs)


def test_two_sectors_are_the_papers_quadrants():
    assert sector_signs(2) == ((1, 1), (1, -1), (-1, 1), (-1, -1))
    assert QUADRANTS == {1: (1, 1), 2: (1, -1), 3: (-1, 1), 4: (-1, -1)}  # one definition
    m = model_of(load_paper("push-two-fingers"))
    assert np.allclose(m.lines, m.tangents)


def test_words_and_text_with_more_sign_lines():
    m = model_of(load_paper("push-two-fingers", [("settings.sliding_sectors", 3)]))
    assert m.sectors == sector_signs(3)
    p = [0] * m.size
    p[m.names.index("finger-right")] = 5
    assert patterns.describe(m, p) == "virtual sliding at finger-right (sector 5 of 6)"
    assert patterns.pattern_text(p, m).split()[m.names.index("finger-right")] == "s5"
    assert patterns.code_words(3) == "-t1 +t2"


def test_code_bits_and_code_sets():
    assert code_bits([0, 1, 4]).tolist() == [1, 2, 16]
    assert code_set(0b100) == 2  # one code
    assert code_set(0b10011) == frozenset({0, 1, 4})  # a relaxation: the hull of their sectors
    assert code_set(0b10011) is code_set(0b10011)  # remembered
    assert FREE not in range(0, 2 * 6 + 1)
