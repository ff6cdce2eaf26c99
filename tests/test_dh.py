"""rrrr_pin.dh against the paper: Table 1, the A_i matrices, A_4^0, eq. 1 and eq. 2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rrrr_pin.checks import as_vector
from rrrr_pin.errors import InvalidInput, InvalidLinkLengths
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, dh_table, dh_transform, fk_points, fk_position, jacobian

LINK_SETS = [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2), LinkLengths(1.2, 0.4, 0.9, 0.3)]
IDS = ["paper", "small", "long-forearm"]


def random_q(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-math.pi, math.pi, size=(n, 4))


# --- independent pieces written from the paper's text -------------------------------


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def trans(x=0.0, z=0.0):
    out = np.eye(4)
    out[0, 3], out[2, 3] = x, z
    return out


def paper_eq1(q, a):
    """Eq. 1, typed from the paper."""
    a1, a2, a3, a4 = a.as_tuple()
    t1, t2, t3, t4 = q
    r = a2 * math.cos(t2) + a3 * math.cos(t2 + t3) + a4 * math.cos(t2 + t3 + t4)
    return np.array(
        [
            math.cos(t1) * r,
            math.sin(t1) * r,
            a1 + a2 * math.sin(t2) + a3 * math.sin(t2 + t3) + a4 * math.sin(t2 + t3 + t4),
        ]
    )


def paper_a40_rotation(q):
    """The rotation block of the paper's A_4^0, typed from the paper."""
    t1, s = q[0], q[1] + q[2] + q[3]
    c1, s1, c, sn = math.cos(t1), math.sin(t1), math.cos(s), math.sin(s)
    return np.array([[c1 * c, -c1 * sn, s1], [s1 * c, -s1 * sn, -c1], [sn, c, 0.0]])


def paper_eq2_as_printed(q, a):
    """Eq. 2 exactly as printed (including its row 2, column 1)."""
    _, a2, a3, a4 = a.as_tuple()
    t1, t2, t3, t4 = q
    c1, s1 = math.cos(t1), math.sin(t1)
    c2, c23, c234 = math.cos(t2), math.cos(t2 + t3), math.cos(t2 + t3 + t4)
    s2, s23, s234 = math.sin(t2), math.sin(t2 + t3), math.sin(t2 + t3 + t4)
    r = a2 * c2 + a3 * c23 + a4 * c234
    return np.array(
        [
            [-s1 * r, -c1 * (a2 * s2 + a3 * s23 + a4 * s234), -c1 * (a3 * s23 + a4 * s234), -c1 * a4 * s234],
            [-c1 * r, -s1 * (a2 * s2 + a3 * s23 + a4 * s234), -s1 * (a3 * s23 + a4 * s234), -s1 * a4 * s234],
            [0.0, r * 0 + a2 * c2 + a3 * c23 + a4 * c234, a3 * c23 + a4 * c234, a4 * c234],
        ]
    )


def central_difference(f, q, h=1e-6):
    cols = []
    for k in range(4):
        dq = np.zeros(4)
        dq[k] = h
        cols.append((f(q + dq) - f(q - dq)) / (2 * h))
    return np.stack(cols, axis=-1)


# --- Table 1 and the A_i ---------------------------------------------------------------


def test_dh_table_is_table_1():
    a = LinkLengths(1.2, 0.4, 0.9, 0.3)
    rows = dh_table(a)
    assert [(r.a, r.alpha, r.d) for r in rows] == [
        (0.0, math.pi / 2, 1.2),
        (0.4, 0.0, 0.0),
        (0.9, 0.0, 0.0),
        (0.3, 0.0, 0.0),
    ]


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_dh_transform_is_rz_tz_tx_rx(links):
    for q in random_q(50, 1):
        for row, theta in zip(dh_table(links), q, strict=True):
            expected = rot_z(theta) @ trans(z=row.d) @ trans(x=row.a) @ rot_x(row.alpha)
            np.testing.assert_allclose(dh_transform(row, theta), expected, atol=1e-15)


def test_a1_matches_the_printed_matrix():
    t = 0.7
    c, s = math.cos(t), math.sin(t)
    printed = np.array([[c, 0, s, 0], [s, 0, -c, 0], [0, 1, 0, 2.0], [0, 0, 0, 1]])
    np.testing.assert_allclose(dh_transform(dh_table(PAPER_LINKS)[0], t), printed, atol=1e-15)


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_product_of_a_i_is_eq1_and_paper_a40(links):
    for q in random_q(200, 2):
        a40 = np.eye(4)
        for row, theta in zip(dh_table(links), q, strict=True):
            a40 = a40 @ dh_transform(row, theta)
        np.testing.assert_allclose(a40[:3, 3], paper_eq1(q, links), atol=1e-13)
        np.testing.assert_allclose(a40[:3, 3], fk_position(q, links), atol=1e-13)
        np.testing.assert_allclose(a40[:3, :3], paper_a40_rotation(q), atol=1e-13)
        np.testing.assert_array_equal(a40[3], [0, 0, 0, 1])


# --- eq. 1 and eq. 2 --------------------------------------------------------------------


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_fk_position_is_eq1_and_vectorised(links):
    q = random_q(1000, 3)
    batch = fk_position(q, links)
    assert batch.shape == (1000, 3)
    expected = np.array([paper_eq1(qi, links) for qi in q])
    np.testing.assert_allclose(batch, expected, atol=1e-13)
    np.testing.assert_allclose(
        fk_position(q.reshape(10, 100, 4), links), expected.reshape(10, 100, 3), atol=0
    )


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_jacobian_matches_central_differences_of_eq1(links):
    q = random_q(1000, 4)
    jac = jacobian(q, links)
    assert jac.shape == (1000, 3, 4)
    fd = central_difference(lambda x: fk_position(x, links), q)
    np.testing.assert_allclose(jac, fd, atol=1e-8)


def test_jacobian_is_eq2_except_its_sign_slip():
    for q in random_q(100, 5):
        printed = paper_eq2_as_printed(q, PAPER_LINKS)
        ours = jacobian(q, PAPER_LINKS)
        mask = np.ones((3, 4), bool)
        mask[1, 0] = False
        np.testing.assert_allclose(ours[mask], printed[mask], atol=1e-14)
        np.testing.assert_allclose(ours[1, 0], -printed[1, 0], atol=1e-14)


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_fk_points_chain(links):
    for q in random_q(50, 6):
        pts = fk_points(q, links)
        assert pts.shape == (5, 3)
        np.testing.assert_array_equal(pts[0], [0, 0, 0])
        np.testing.assert_allclose(pts[1], [0, 0, links.a1], atol=1e-15)
        np.testing.assert_allclose(pts[4], paper_eq1(q, links), atol=1e-13)
        lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        np.testing.assert_allclose(lengths, links.as_tuple(), atol=1e-13)


@pytest.mark.parametrize("links", LINK_SETS, ids=IDS)
def test_workspace_radii_by_brute_force(links):
    # The distance from the shoulder depends on q3 and q4 only: sample them densely.
    t3, t4 = np.meshgrid(np.linspace(-math.pi, math.pi, 721), np.linspace(-math.pi, math.pi, 721))
    q = np.stack([np.zeros_like(t3), np.zeros_like(t3), t3, t4], axis=-1)
    d = np.linalg.norm(fk_position(q, links) - [0, 0, links.a1], axis=-1)
    assert d.max() <= links.reach + 1e-12
    assert d.max() == pytest.approx(links.reach, abs=1e-9)
    assert d.min() >= links.inner_radius - 1e-12
    assert d.min() == pytest.approx(links.inner_radius, abs=1e-2)


# --- validation ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("values", "shown"),
    [
        ((float("nan"), 1, 1, 0.5), "nan"),
        ((2, float("inf"), 1, 0.5), "inf"),
        ((2, 1, -math.inf, 0.5), "-inf"),
        ((2, 1, 1, 0.0), "0.0"),
        ((2, -1.5, 1, 0.5), "-1.5"),
        ((2, 1, "abc", 0.5), "'abc'"),
        ((2, 1, None, 0.5), "None"),
        ((2, True, 1, 0.5), "True"),
    ],
)
def test_link_lengths_refuse_bad_values(values, shown):
    with pytest.raises(InvalidLinkLengths) as info:
        LinkLengths(*values)
    assert shown in str(info.value)
    with pytest.raises(InvalidLinkLengths):
        LinkLengths.from_sequence(values)
    assert isinstance(info.value, InvalidInput) and isinstance(info.value, ValueError)


@pytest.mark.parametrize("values", [(2, 1, 1), (2, 1, 1, 0.5, 0.1), (), "2115", 7])
def test_link_lengths_refuse_wrong_count(values):
    with pytest.raises(InvalidLinkLengths) as info:
        LinkLengths.from_sequence(values)
    assert repr(values) in str(info.value) or repr(list(values)) in str(info.value)


def test_link_lengths_accept_numbers_and_store_floats():
    a = LinkLengths.from_sequence(np.array([2, 1, 1, 0.5]))
    assert a == PAPER_LINKS
    assert all(type(v) is float for v in a.as_tuple())
    assert a.reach == 2.5 and a.inner_radius == 0.0
    with pytest.raises(AttributeError):
        a.a1 = 3.0  # frozen


@pytest.mark.parametrize(
    ("value", "why"),
    [
        ([1, 2, 3], "4 values"),
        ([[1, 2, 3, 4, 5]], "4 values"),
        (3.0, "4 values"),
        ([1, 2, float("nan"), 4], "NaN"),
        (["a", 1, 2, 3], "not numeric"),
        ([1, 2, None, 4], "not numeric"),
        ([True, False, True, True], "not numeric"),
    ],
)
def test_as_vector_refuses(value, why):
    with pytest.raises(InvalidInput) as info:
        as_vector(value, size=4, what="q")
    assert why in str(info.value) and str(info.value).startswith("q ")


def test_as_vector_accepts_batches():
    out = as_vector([[1, 2, 3, 4], [5, 6, 7, 8]], size=4, what="q")
    assert out.dtype == float and out.shape == (2, 4)


@pytest.mark.parametrize("q", [[0, 0, 0], [0, 0, 0, 0, 0], np.zeros((5, 3)), 0.0])
def test_kernels_refuse_a_wrong_number_of_angles(q):
    with pytest.raises(InvalidInput, match="4"):
        fk_position(q, PAPER_LINKS)
    with pytest.raises(InvalidInput, match="4"):
        jacobian(q, PAPER_LINKS)
    with pytest.raises(InvalidInput):
        fk_points(q, PAPER_LINKS)


def test_fk_points_refuses_batches_and_nan():
    with pytest.raises(InvalidInput, match="one configuration"):
        fk_points(np.zeros((2, 4)), PAPER_LINKS)
    with pytest.raises(InvalidInput, match="NaN"):
        fk_points([0, 0, float("nan"), 0], PAPER_LINKS)
