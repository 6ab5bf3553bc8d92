"""arrangements.py: the open cells of central hyperplane arrangements, by linear algebra alone."""

from __future__ import annotations

import itertools

import numpy as np

from robustness_cli.kinematics import arrangements


def test_cells_of_three_planes_in_space():
    """x, y and z = 0 cut space into 8 octants."""
    cells = arrangements.arrangement(np.eye(3))
    assert sorted(map(tuple, cells.signs.tolist())) == sorted(
        (a, b, c) for a in (1, -1) for b in (1, -1) for c in (1, -1))
    assert np.all(np.sign(cells.interior @ np.eye(3)) == cells.signs)


def test_cells_of_lines_in_the_plane_and_parallel_forms():
    forms = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [-2.0, -2.0]])  # the last is parallel
    cells = arrangements.arrangement(forms)
    assert len(cells) == 6
    assert np.all(cells.signs[:, 2] == -cells.signs[:, 3])
    assert np.all(np.sign(cells.interior @ forms.T) == cells.signs)


def test_cells_with_a_lineality_space_and_splits():
    forms = np.array([[1.0, 0.0, 0.0]])
    cells = arrangements.arrangement(forms)
    assert len(cells) == 2
    assert cells.split_by([[0.0, 1.0, 0.0]]).all()  # varies along the free directions
    assert not cells.split_by([[1.0, 0.0, 0.0]]).any()
    assert not cells.split_by(np.zeros((0, 3))).any()


def _is_cell(forms, signs):
    """An independent check: is {x : s_i f_i . x >= 1} nonempty (scipy's LP)?"""
    from scipy.optimize import linprog

    a = -np.asarray(signs)[:, None] * forms
    res = linprog(np.zeros(forms.shape[1]), A_ub=a, b_ub=-np.ones(len(forms)),
                  bounds=[(None, None)] * forms.shape[1])
    return res.status == 0


def test_degenerate_arrangements_against_an_lp_check():
    """Several planes through one line (rays on more hyperplanes than needed), a lineality space
    and repeated forms: the cells are exactly the sign vectors an LP finds nonempty, and every
    listed extreme ray lies on its cell's closure."""
    rng = np.random.default_rng(3)
    around = arrangements.null_space(np.array([[1.0, 2.0, -1.0, 0.5]]))  # (4, 3): all contain a line
    cases = [
        np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [1, 1, 1, 0], [0, 0, 0, 1.0]]),
        np.vstack([(around @ rng.normal(size=(3, 5))).T, [[0, 0, 1.0, 1.0]]]),
        rng.normal(size=(6, 4)),
        np.repeat(rng.normal(size=(3, 5)), 2, axis=0) * np.array([[1.0], [-2.0]] * 3),
    ]
    for forms in cases:
        cells = arrangements.arrangement(forms)
        found = set(map(tuple, cells.signs.tolist()))
        assert len(found) == len(cells)
        every = {s for s in itertools.product((1, -1), repeat=len(forms)) if _is_cell(forms, s)}
        assert found == every
        assert np.all(np.sign(cells.interior @ forms.T) == cells.signs)
        vals = cells.rays[cells.ray_of] @ forms.T
        assert np.all(vals * cells.signs[cells.cell_of] >= -1e-9)
