"""contact_model.py: the matrices of Section III and the scaling of eqs. (23) and (24)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import box_on_floor, evaluate, floor_face, load_paper, model_of, r_norm, scenario

from robustness_cli import contact_model
from robustness_cli.shapes import geometry
from robustness_cli.tolerances import values_equal


def test_paper_directions_are_eq_35():
    d = contact_model.paper_directions()
    assert d.shape == (76, 6)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    np.testing.assert_allclose(d[:12], np.vstack([s * np.eye(6)[k] for k in range(6) for s in (1, -1)]))
    assert set(map(tuple, np.round(d[12:] * np.sqrt(6)).astype(int))) == {
        tuple(s) for s in np.array(np.meshgrid(*[[1, -1]] * 6)).T.reshape(-1, 6)}
    # closed under negation: no direction is favoured
    assert {tuple(np.round(-x, 12)) for x in d} == {tuple(np.round(x, 12)) for x in d}
    np.testing.assert_allclose(contact_model.axis_directions(), d[:12])


def test_push_stationary_model():
    m = model_of(load_paper("push-stationary"))
    assert m.size == 5
    np.testing.assert_allclose(m.q_known, [0, 0, -9.8, 0, 0, 0])
    # eq. (24): R = diag(I3, M J^-1) with J = diag(5/12, 5/12, 2/3)
    np.testing.assert_allclose(m.scaling, np.diag([1, 1, 1, 12 / 5, 12 / 5, 3 / 2]))
    np.testing.assert_allclose(m.scaling_factor.T @ m.scaling_factor, m.scaling)
    assert np.allclose(m.scaling_factor, np.triu(m.scaling_factor))
    assert m.directions.shape == (76, 6)
    for e in m.edges:
        assert e.shape == (36, 3)
    assert not m.sliding.any() and not m.force_mode.any()
    np.testing.assert_array_equal(m.eligible, np.arange(5))
    np.testing.assert_allclose(m.tangents[0], [[1, 0, 0], [0, 1, 0]])


def test_sliding_contacts_get_one_kinetic_edge():
    m = model_of(load_paper("push-one-finger"))
    by = dict(zip(m.names, range(m.size), strict=True))
    floor = [by[n] for n in m.names if n.startswith("floor")]
    assert m.sliding[floor].all() and not m.sliding[by["finger"]]
    for i in floor:
        assert m.edges[i].shape == (1, 3)
        np.testing.assert_allclose(m.edges[i][0], geometry.unit([0.3, 0, 1]))  # opposes sliding in -x
    assert m.edges[by["finger"]].shape == (36, 3)
    np.testing.assert_array_equal(m.eligible, [by["finger"]])


def test_finger_jacobians_default():
    m = model_of(load_paper("tumbling"))
    by = dict(zip(m.names, range(m.size), strict=True))
    assert m.jacobian[by["finger-position"]].shape == (3, 0)  # infinite servo stiffness
    np.testing.assert_allclose(m.jacobian[by["finger-force"]], [[1], [0], [0]])  # free along its normal
    assert m.jacobian[by["edge/1"]].shape == (3, 0)
    assert m.force_mode[by["finger-force"]] and m.commanded_force[by["finger-force"]] == 10
    assert m.commanded_force[by["finger-position"]] == 0
    # R of the 1 x 1 x 2 box: M J^-1 with J = diag(5/12, 5/12, 1/6)
    np.testing.assert_allclose(m.scaling[3:, 3:], np.diag([12 / 5, 12 / 5, 6]))


def test_explicit_jacobian_is_used():
    data = box_on_floor([floor_face(), {"name": "f", "position": [0.5, 0, 0], "normal": [-1, 0, 0],
                                        "touches": "finger", "jacobian": [[1, 0], [0, 1], [0, 0]]}])
    m = model_of(scenario(data))
    np.testing.assert_allclose(m.jacobian[-1], [[1, 0], [0, 1], [0, 0]])


def test_wrench_block_is_eq_5():
    m = model_of(load_paper("push-two-fingers"))
    for i in range(m.size):
        f = np.array([0.3, -1.2, 2.0])
        w = m.wrench_block(i) @ f
        np.testing.assert_allclose(w[:3], f)
        np.testing.assert_allclose(w[3:], np.cross(m.lever[i], f))


def test_disturbance_directions_have_unit_r_norm():
    for name in ("push-stationary", "tumbling"):
        m = model_of(load_paper(name))
        for l_i, q in zip(m.directions, m.disturbance_directions, strict=True):
            assert r_norm(m, q) == pytest.approx(np.linalg.norm(l_i))
        # R^(-1/2) is the inverse Cholesky factor: U q = l
        np.testing.assert_allclose(m.disturbance_directions @ m.scaling_factor.T, m.directions, atol=1e-12)


def test_full_scaling_matrix_uses_the_cholesky_factor():
    a = np.eye(6) + 0.2 * (np.ones((6, 6)) - np.eye(6))
    m = model_of(scenario(box_on_floor([floor_face()], settings={"scaling": a.tolist()})))
    np.testing.assert_allclose(m.scaling, a)
    for _l_i, q in zip(m.directions, m.disturbance_directions, strict=True):
        assert r_norm(m, q) == pytest.approx(1.0)


def test_levers_are_about_the_centre_of_mass():
    data = box_on_floor([floor_face()])
    data["object"] = {"mass": 1, "inertia": np.diag([0.1, 0.2, 0.3]).tolist(), "center_of_mass": [0.1, -0.2, 0]}
    m = model_of(scenario(data))
    np.testing.assert_allclose(m.lever[0], [0.5 - 0.1, 0.5 + 0.2, -0.5])


def test_value_does_not_depend_on_the_frame_origin():
    """Moving the frame origin (every position and the centre of mass alike) changes nothing."""
    base = box_on_floor([floor_face(), {"name": "f", "position": [0.5, 0.1, 0], "normal": [-1, 0, 0],
                                        "touches": "finger", "mode": "force", "normal_force": 2}],
                        friction=0.4)
    inertia = geometry.box_inertia((1, 1, 1), 1.0).tolist()
    values = []
    for shift in ([0, 0, 0], [3, -1, 2]):
        data = {**base, "contacts": [dict(c) for c in base["contacts"]]}
        data["object"] = {"mass": 1, "inertia": inertia, "center_of_mass": shift}
        for c in data["contacts"]:
            if "face" in c:
                c["face"] = [list(np.add(v, shift)) for v in c["face"]]
            else:
                c["position"] = list(np.add(c["position"], shift))
        values.append(evaluate(data).minimax)
    assert np.isfinite(values[0]) and values[0] > 0
    assert values_equal(values[0], values[1]), values


def test_tangent_rotation_setting_turns_every_basis():
    m0 = model_of(scenario(box_on_floor([floor_face()])))
    m1 = model_of(scenario(box_on_floor([floor_face()], settings={"tangent_rotation_deg": 45})))
    np.testing.assert_allclose(m1.tangents[0][0], geometry.unit([1, 1, 0]), atol=1e-12)
    np.testing.assert_allclose(m0.tangents[0][0], [1, 0, 0])
