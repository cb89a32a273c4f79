"""Capacity-margin kernel of ``cdpr workspace`` against independent oracles.

- exact answers on tiny hand-made robots (W = I, W = [I, -I]);
- the textbook hyperplane-shifting formula (SVD normal of every 5-column subset);
- soundness: >= 10,000 random poses per preset (case 1, CoGiRo), verdict against
  an LP per corner (scipy linprog / HiGHS); never feasible where the LP is not,
  and equal outside the documented boundary band;
- the margin value as a distance, by LPs along rays (max t: c + t d feasible);
- rank deficiency, wrench closure against an LP, grid layout, jobs independence.
"""

from __future__ import annotations

from math import comb
from pathlib import Path

import numpy as np
import pytest

from cdpr_cli.model.geometry import wrench_matrices
from cdpr_cli.workspace import oracle
from cdpr_cli.workspace.grid import build_grid, compute_map, grid_shape, numba_threads
from cdpr_cli.workspace.margin import (
    capacity_margin,
    closure_margin,
    closure_tolerance,
    margin_of_matrices,
    subset_tables,
)
from cdpr_cli.workspace.robot import WorkspaceRobot

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def _robot(name: str) -> WorkspaceRobot:
    from cdpr_cli.scenario.loader import load_scenario

    return WorkspaceRobot.from_scenario(load_scenario(SCENARIOS / name).model)


@pytest.fixture(scope="module")
def case1() -> WorkspaceRobot:
    return _robot("case1.yaml")


@pytest.fixture(scope="module")
def cogiro() -> WorkspaceRobot:
    return _robot("cogiro.yaml")


def _frame(name: str) -> tuple[np.ndarray, np.ndarray]:
    from cdpr_cli.scenario.loader import load_scenario

    frame = load_scenario(SCENARIOS / name).model.robot.frame
    assert frame is not None
    return np.array(frame.min), np.array(frame.max)


def _random_poses(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, n: int,
                  angle: float) -> np.ndarray:
    poses = np.empty((n, 6))
    poses[:, :3] = rng.uniform(lo, hi, size=(n, 3))
    poses[:, 3:] = rng.uniform(-angle, angle, size=(n, 3))
    return poses


def _scale(length: float) -> np.ndarray:
    return np.array([1.0, 1.0, 1.0, 1.0 / length, 1.0 / length, 1.0 / length])


# --- exact answers -----------------------------------------------------------------------------


def test_subset_tables_enumerate_every_five_column_subset() -> None:
    for m in range(6, 12):
        t = subset_tables(m)
        assert t.s.size == comb(m, 5)
        # map to real columns with basis = 0..5, non-basis = 6..m-1: all distinct 5-subsets
        subsets = set()
        for s, miss, nb in zip(t.s, t.missing, t.nonbasis, strict=True):
            basis_in = set(range(6)) - set(miss[: s + 1].tolist())
            cols = frozenset(basis_in | {6 + j for j in nb[:s].tolist()})
            assert len(cols) == 5
            subsets.add(cols)
        assert len(subsets) == comb(m, 5)


def test_six_cables_identity_is_a_box() -> None:
    # W = I: the available set is the box [tmin, tmax]^6, margin = distance to its faces
    W = np.eye(6)
    c = np.array([1.0, 2.0, 3.0, -1.0, 0.5, 0.0])
    res = margin_of_matrices(W, c, -2.0, 4.0)
    assert res.margin[0] == pytest.approx(1.0, abs=1e-12)  # 4 - 3
    box = np.array([0.1, 0.2, 0.3, 0.0, 0.0, 0.0])
    res = margin_of_matrices(W, c, -2.0, 4.0, box)
    assert res.margin[0] == pytest.approx(0.7, abs=1e-12)  # 4 - 3 - 0.3
    res = margin_of_matrices(W, c + np.array([0, 0, 2.5, 0, 0, 0]), -2.0, 4.0)
    assert res.margin[0] == pytest.approx(-1.5, abs=1e-12)
    assert not res.feasible[0]


def test_twelve_cables_plus_minus_identity_with_degenerate_subsets() -> None:
    # W = [I, -I], tau in [0, 1]: Z = [-1, 1]^6. Most 5-subsets contain e_i and -e_i
    # (degenerate) and must be skipped; moments scaled by L = 0.5 double their share.
    W = np.hstack([np.eye(6), -np.eye(6)])
    c = np.array([0.2, -0.3, 0.0, 0.1, 0.0, 0.2])
    res = margin_of_matrices(W, c, 0.0, 1.0, moment_length=1.0)
    assert res.margin[0] == pytest.approx(0.7, abs=1e-12)
    res = margin_of_matrices(W, c, 0.0, 1.0, moment_length=0.5)
    # scaled set [-1,1]^3 x [-2,2]^3, scaled centre (0.2,-0.3,0,0.2,0,0.4): min(0.7, 1.6) = 0.7
    assert res.margin[0] == pytest.approx(0.7, abs=1e-12)
    res = margin_of_matrices(W, c, 0.0, 1.0, [0.0, 0.0, 0.0, 0.0, 0.0, 0.7], moment_length=0.5)
    # moment box 0.7 N m -> 1.4 scaled, plus 0.4: 2 - 1.8 = 0.2
    assert res.margin[0] == pytest.approx(0.2, abs=1e-12)


@pytest.mark.parametrize("m", [6, 7, 8, 9, 10, 11])
def test_matches_textbook_hyperplane_shifting(m: int) -> None:
    rng = np.random.default_rng(m)
    Ws = rng.normal(size=(60, 6, m))
    tmin = rng.uniform(0.0, 1.0, m)
    tmax = tmin + rng.uniform(0.5, 3.0, m)
    centres = np.einsum("kij,j->ki", Ws, 0.5 * (tmin + tmax)) + rng.normal(scale=0.5,
                                                                            size=(60, 6))
    half = rng.uniform(0.0, 0.2, 6)
    res = margin_of_matrices(Ws, centres, tmin, tmax, half, moment_length=0.7)
    ref = np.array([oracle.margin_by_svd(Ws[k], centres[k], tmin, tmax, half, 0.7)[0]
                    for k in range(60)])
    np.testing.assert_allclose(res.margin, ref, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("name", ["case1.yaml", "cogiro.yaml"])
def test_kernel_matches_textbook_on_presets(name: str) -> None:
    rob = _robot(name)
    lo, hi = _frame(name)
    rng = np.random.default_rng(1)
    poses = _random_poses(rng, lo, hi, 150, 0.4)
    half = np.array([5.0, 5.0, 5.0, 0.5, 0.5, 0.5])
    Ws = wrench_matrices(poses, rob.base, rob.platform)
    c = rob.static_wrench()
    for h in (None, half):
        res = capacity_margin(poses, rob, half_widths=h)
        ref = np.array([oracle.margin_by_svd(Ws[k], c, rob.tension_min, rob.tension_max, h,
                                             rob.moment_length)[0] for k in range(len(poses))])
        scale = float(np.max(rob.tension_max))
        np.testing.assert_allclose(res.margin, ref, rtol=0, atol=1e-10 * scale)


# --- soundness against the LP ------------------------------------------------------------------


def _near_boundary(rob: WorkspaceRobot, poses: np.ndarray, margin: np.ndarray,
                   n: int) -> np.ndarray:
    """Poses within rounding of the boundary, by bisection between feasible and infeasible ones."""
    good = poses[margin > 0][:n]
    bad = poses[margin < 0][:n]
    k = min(len(good), len(bad))
    a, b = good[:k].copy(), bad[:k].copy()
    for _ in range(45):
        mid = 0.5 * (a + b)
        ok = capacity_margin(mid, rob).margin >= 0
        a[ok] = mid[ok]
        b[~ok] = mid[~ok]
    return np.vstack([a, b])


@pytest.mark.parametrize(("name", "angle"), [("case1.yaml", 0.3), ("cogiro.yaml", 0.3)])
def test_verdict_agrees_with_lp_on_10000_poses(name: str, angle: float) -> None:
    rob = _robot(name)
    lo, hi = _frame(name)
    rng = np.random.default_rng(2024)
    poses = _random_poses(rng, lo, hi, 9_000, angle)
    first = capacity_margin(poses, rob).margin
    poses = np.vstack([poses, _near_boundary(rob, poses, first, 500)])
    assert len(poses) >= 10_000
    res = capacity_margin(poses, rob)
    Ws = wrench_matrices(poses, rob.base, rob.platform)
    c = rob.static_wrench()
    lp = np.array([oracle.lp_feasible(W, c, rob.tension_min, rob.tension_max) for W in Ws])
    ours = res.feasible
    tol = rob.tolerance()
    outside = np.abs(res.margin) > tol
    # never feasible where the LP says infeasible, band or not
    unsound = np.flatnonzero(ours & ~lp)
    assert unsound.size == 0, (poses[unsound[:5]], res.margin[unsound[:5]])
    # and the same verdict everywhere outside the band
    differ = np.flatnonzero((ours != lp) & outside)
    assert differ.size == 0, (poses[differ[:5]], res.margin[differ[:5]])
    # the test is not vacuous: both verdicts occur, and near-boundary poses were tested
    assert 0.2 < ours.mean() < 0.8
    assert np.count_nonzero(~outside) >= 100


def test_wrench_box_verdict_agrees_with_lp_per_corner(case1: WorkspaceRobot) -> None:
    lo, hi = _frame("case1.yaml")
    rng = np.random.default_rng(7)
    poses = _random_poses(rng, lo, hi, 70, 0.2)
    half = np.array([4.0, 4.0, 4.0, 0.3, 0.3, 0.3])
    res = capacity_margin(poses, case1, half_widths=half)
    Ws = wrench_matrices(poses, case1.base, case1.platform)
    corners = oracle.box_corners(case1.static_wrench(), half)
    assert corners.shape == (64, 6)
    lp = np.array([all(oracle.lp_feasible(W, w, case1.tension_min, case1.tension_max)
                       for w in corners) for W in Ws])
    outside = np.abs(res.margin) > case1.tolerance()
    assert not np.any(res.feasible & ~lp)
    assert np.array_equal(res.feasible[outside], lp[outside])
    assert 0 < np.count_nonzero(lp) < len(lp)


# --- the margin value ----------------------------------------------------------------------------


def test_margin_is_the_distance_to_the_boundary(case1: WorkspaceRobot) -> None:
    """Along the nearest facet's normal the LP ray hits the boundary at exactly the margin;
    along any other direction it goes at least as far, and the ball of that radius is feasible."""
    rng = np.random.default_rng(3)
    poses = np.array([[1.0, 1.0, 1.5, 0.0, 0.0, 0.0], [0.8, 1.2, 2.2, 0.1, -0.1, 0.2],
                      [1.3, 0.7, 1.0, 0.0, 0.2, 0.0], [1.0, 0.9, 2.8, -0.1, 0.0, 0.1]])
    res = capacity_margin(poses, case1)
    S = _scale(case1.moment_length)
    c = case1.static_wrench() * S
    for pose, margin in zip(poses, res.margin, strict=True):
        assert margin > 1.0
        W = wrench_matrices(pose[None], case1.base, case1.platform)[0] * S[:, None]
        _, normal = oracle.margin_by_svd(W, c, case1.tension_min, case1.tension_max)
        hit = oracle.ray_length(W, c, normal, case1.tension_min, case1.tension_max)
        assert hit == pytest.approx(margin, rel=1e-6)
        for _ in range(20):
            d = rng.normal(size=6)
            d /= np.linalg.norm(d)
            assert oracle.ray_length(W, c, d, case1.tension_min,
                                     case1.tension_max) >= margin * (1 - 1e-7)
            assert oracle.lp_feasible(W, c + 0.999 * margin * d, case1.tension_min,
                                      case1.tension_max)
        assert not oracle.lp_feasible(W, c + 1.001 * margin * normal, case1.tension_min,
                                      case1.tension_max)


def test_negative_margin_bounds_the_distance(case1: WorkspaceRobot) -> None:
    # outside Z, -margin is the largest facet violation: at most the Euclidean distance to Z,
    # itself at most sqrt(6) times the L-inf distance (an LP)
    poses = np.array([[0.2, 0.2, 3.8, 0, 0, 0], [1.9, 1.0, 3.5, 0, 0, 0.3]])
    res = capacity_margin(poses, case1)
    S = _scale(case1.moment_length)
    for pose, margin in zip(poses, res.margin, strict=True):
        assert margin < 0
        W = wrench_matrices(pose[None], case1.base, case1.platform)[0] * S[:, None]
        c = case1.static_wrench() * S
        ref, _ = oracle.margin_by_svd(W, c, case1.tension_min, case1.tension_max)
        assert margin == pytest.approx(ref, rel=1e-9)
        dist_inf = oracle.linf_distance(W, c, case1.tension_min, case1.tension_max)
        assert dist_inf > 0
        assert -margin <= np.sqrt(6) * dist_inf * (1 + 1e-6)  # |.|_2 <= sqrt(6) |.|_inf


# --- rank deficiency and closure ---------------------------------------------------------------


@pytest.fixture(scope="module")
def corner_pairing(case1: WorkspaceRobot) -> WorkspaceRobot:
    """Case 1 with each cable at its own corner: W has rank 5 at centred poses."""
    centre = np.array([1.0, 1.0, 2.0])
    plat = 0.1 * np.sign(case1.base - centre)
    return WorkspaceRobot(case1.base, plat, case1.tension_min, case1.tension_max,
                          mass=case1.mass, gravity=case1.gravity)


def test_rank_deficient_poses_are_flagged_and_settled_by_lp(corner_pairing: WorkspaceRobot
                                                            ) -> None:
    poses = np.array([[1.0, 1.0, 2.0, 0, 0, 0], [1.0, 1.0, 1.0, 0, 0, 0],
                      [1.0, 1.0, 2.0, 0, 0, 1e-3]])
    Ws = wrench_matrices(poses, corner_pairing.base, corner_pairing.platform)
    assert np.linalg.matrix_rank(Ws[0]) == 5
    res = capacity_margin(poses, corner_pairing)
    assert res.rank_deficient.tolist() == [True, True, False]
    # feasible within the 5-D set: margin exactly 0, verdict feasible, as the LP says
    assert res.margin[:2].tolist() == [0.0, 0.0]
    assert all(oracle.lp_feasible(W, corner_pairing.static_wrench(), 0.0, 200.0)
               for W in Ws[:2])
    # a yaw of 1 mrad gives rank 6 with a thin set and a negative margin
    assert res.margin[2] < -corner_pairing.tolerance()
    assert not oracle.lp_feasible(Ws[2], corner_pairing.static_wrench(), 0.0, 200.0)
    # a required set that leaves the 5-D span: margin < 0 (minus the L-inf distance)
    box = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5])  # yaw moment, which rank-5 W cannot make
    res = capacity_margin(poses[:1], corner_pairing, half_widths=box)
    assert res.rank_deficient[0]
    S = _scale(corner_pairing.moment_length)
    corner = corner_pairing.static_wrench() + box
    expected = oracle.linf_distance(Ws[0] * S[:, None], corner * S, 0.0, 200.0)
    assert res.margin[0] == pytest.approx(-expected, rel=1e-6)
    assert res.margin[0] < 0
    # closure is false at rank-deficient poses
    assert closure_margin(poses[:1], corner_pairing).margin[0] == 0.0


def test_closure_agrees_with_lp(case1: WorkspaceRobot, cogiro: WorkspaceRobot) -> None:
    rng = np.random.default_rng(11)
    for rob, name in ((case1, "case1.yaml"), (cogiro, "cogiro.yaml")):
        lo, hi = _frame(name)
        poses = _random_poses(rng, lo - 0.5, hi + 0.5, 700, 0.6)
        res = closure_margin(poses, rob)
        tol = closure_tolerance(rob)
        Ws = wrench_matrices(poses, rob.base, rob.platform)
        lp = np.array([oracle.lp_closure(W) > 1e-9 and np.linalg.matrix_rank(W) == 6
                       for W in Ws])
        ours = res.margin > tol
        outside = np.abs(res.margin) > tol
        assert not np.any(ours & ~lp)
        assert np.array_equal(ours[outside], lp[outside])
        assert 0 < np.count_nonzero(ours)
    # a suspended robot is never in wrench closure while every attachment point is below
    # every anchor (all cables pull upwards; no null vector can be positive)
    lo, hi = _frame("cogiro.yaml")
    hi[2] = 4.0
    below = _random_poses(rng, lo, hi, 500, 0.1)
    assert np.count_nonzero(closure_margin(below, cogiro).margin > 1e-6) == 0


def test_closure_of_plus_minus_identity() -> None:
    W = np.hstack([np.eye(6), -np.eye(6)])
    res = margin_of_matrices(W, np.zeros(6), 0.0, 1.0)
    assert res.margin[0] == pytest.approx(1.0)


# --- grid and parallel evaluation --------------------------------------------------------------


def test_grid_is_cell_centred_and_exact_on_divisible_sides() -> None:
    assert grid_shape((0, 0, 0), (2, 2, 4), 0.05) == (40, 40, 80)
    assert grid_shape((0, 0, 0), (2, 2, 4), (0.3, 0.5, 4.0)) == (7, 4, 1)
    g = build_grid((0, 0, 0), (2, 2, 4), 0.5)
    np.testing.assert_allclose(g.x, [0.25, 0.75, 1.25, 1.75])
    np.testing.assert_allclose(g.z, np.arange(8) * 0.5 + 0.25)
    assert g.cell_volume == pytest.approx(0.125)
    assert g.n_points * g.cell_volume == pytest.approx(16.0)
    g = build_grid((-1, 0, 0), (1, 1, 1), 0.3)  # spacing shrinks to divide the side
    assert g.shape == (7, 4, 4)
    assert np.all(g.spacing <= 0.3)
    with pytest.raises(ValueError):
        build_grid((0, 0, 0), (1, -1, 1), 0.1)


def test_map_does_not_depend_on_jobs_or_chunks(case1: WorkspaceRobot) -> None:
    g = build_grid((0, 0, 0), (2, 2, 4), 0.1)
    rot = [(0.0, 0.0, 0.0), (0.0, 0.0, 0.2)]
    a = compute_map(case1, g, rot, jobs=1, chunk=997)
    b = compute_map(case1, g, rot, jobs=2, chunk=1 << 16)
    assert a.margin.shape == (2, 20, 20, 40)
    assert np.array_equal(a.margin, b.margin)
    assert np.array_equal(a.feasible_all, np.all(a.margin >= 0, axis=0))
    s = a.summary()
    assert s["feasible_volume"] == pytest.approx(s["n_feasible"] * 0.001)
    assert s["margin_min"] <= s["margin_median"] <= s["margin_max"]
    # orientation 0 of the map is the single-orientation map
    c = compute_map(case1, g, rot[:1], jobs=1)
    assert np.array_equal(c.margin[0], a.margin[0])
    # poses in C order: margin[k, i, j, l] is the pose (x_i, y_j, z_l, rot_k)
    pose = np.array([[g.x[3], g.y[5], g.z[7], 0.0, 0.0, 0.2]])
    assert capacity_margin(pose, case1).margin[0] == a.margin[1, 3, 5, 7]


def test_numba_threads_restores_the_setting() -> None:
    import numba

    before = numba.get_num_threads()
    with numba_threads(99) as n:
        assert 1 <= n <= numba.config.NUMBA_NUM_THREADS
        assert numba.get_num_threads() == n
    assert numba.get_num_threads() == before
