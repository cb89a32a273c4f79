"""Cable interference (``cdpr_cli.model.interference``) against brute-force oracles.

Every oracle here is independent of the closed forms: points sampled densely along both
segments (NumPy), refined by SciPy's bounded L-BFGS-B from the best sample (the squared
distance is convex, so the refinement reaches the global minimum); the platform test by
SciPy's Delaunay triangulation of the attachment points; the rotation by SciPy's
``Rotation.from_euler("ZYX", [phi_z, phi_y, phi_x])``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial import Delaunay
from scipy.spatial.transform import Rotation

from cdpr_cli.model.interference import (
    CABLE_CABLE,
    CABLE_OBSTACLE,
    CABLE_PLATFORM,
    InterferenceModel,
    cable_segments,
    collisions_at,
    interference_of_poses,
    path_interference,
    segment_box_distance,
    segment_distance,
)
from cdpr_cli.scenario.loader import load_scenario

ROOT = Path(__file__).resolve().parents[1]
IPANEMA2 = ROOT / "scenarios" / "robots" / "ipanema2.yaml"
SAMPLES = 201


def refine_pair(p0, p1, q0, q1, s0: float, t0: float) -> float:
    """L-BFGS-B on the squared distance from the sample pair (s0, t0), analytic gradient."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0

    def f(x):
        e = r + x[0] * d1 - x[1] * d2
        return float(e @ e), np.array([2 * e @ d1, -2 * e @ d2])

    res = minimize(f, [s0, t0], jac=True, bounds=[(0, 1), (0, 1)], method="L-BFGS-B",
                   options={"ftol": 1e-14, "gtol": 1e-12, "maxiter": 200})
    return float(np.sqrt(max(res.fun, 0.0)))


def brute_segment_distance(p0, p1, q0, q1) -> float:
    """Dense sampling of both segments, then L-BFGS-B from the best sample pair."""
    s = np.linspace(0.0, 1.0, SAMPLES)
    P = p0 + s[:, None] * (p1 - p0)
    Q = q0 + s[:, None] * (q1 - q0)
    D = np.linalg.norm(P[:, None, :] - Q[None, :, :], axis=2)
    i, j = np.unravel_index(int(np.argmin(D)), D.shape)
    return float(min(refine_pair(p0, p1, q0, q1, s[i], s[j]), D.min()))


def brute_box_distance(p0, p1, lo, hi) -> float:
    s = np.linspace(0.0, 1.0, 20 * SAMPLES)
    P = p0 + s[:, None] * (p1 - p0)
    d = np.linalg.norm(P - np.clip(P, lo, hi), axis=1)
    k = int(np.argmin(d))

    def f(x):
        x0 = p0 + x[0] * (p1 - p0)
        e = x0 - np.clip(x0, lo, hi)
        return float(e @ e)

    res = minimize(f, [s[k]], bounds=[(0, 1)], method="L-BFGS-B",
                   options={"ftol": 1e-20, "gtol": 1e-14})
    return float(min(np.sqrt(max(res.fun, 0.0)), d.min()))


def random_layout(rng: np.random.Generator, m: int = 8) -> tuple[np.ndarray, np.ndarray]:
    base = rng.uniform([-4, -3, 0], [4, 3, 5], (m, 3))
    platform = rng.uniform(-0.6, 0.6, (m, 3))
    return base, platform


def test_cable_segments_are_anchor_to_world_platform_point() -> None:
    rng = np.random.default_rng(1)
    base, platform = random_layout(rng)
    model = InterferenceModel(base, platform)
    for _ in range(20):
        pose = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-0.8, 0.8, 3)])
        R = Rotation.from_euler("ZYX", pose[[5, 4, 3]]).as_matrix()
        ends = cable_segments(pose, model)
        np.testing.assert_allclose(ends[:, :3], base, atol=0)
        np.testing.assert_allclose(ends[:, 3:], platform @ R.T + pose[:3], atol=1e-13)


def test_segment_distances_equal_brute_force_on_random_layouts() -> None:
    """All 28 pairs of 8 cables at 40 random layouts and poses (1,120 pairs), plus pairs
    made nearly parallel and crossing: closed form = brute force to 1e-6 m."""
    rng = np.random.default_rng(2)
    worst = 0.0
    n = 0
    for _ in range(40):
        base, platform = random_layout(rng)
        pose = np.concatenate([rng.uniform([-1, -1, 1.5], [1, 1, 3.5]), rng.uniform(-0.6, 0.6, 3)])
        ends = cable_segments(pose, InterferenceModel(base, platform))
        for i in range(8):
            for j in range(i + 1, 8):
                d = segment_distance(ends[i, :3], ends[i, 3:], ends[j, :3], ends[j, 3:])
                b = brute_segment_distance(ends[i, :3], ends[i, 3:], ends[j, :3], ends[j, 3:])
                worst = max(worst, abs(d - b))
                n += 1
    # degenerate layouts: parallel (offset), collinear overlapping, crossing, touching ends
    p0, p1 = np.array([0.0, 0, 0]), np.array([2.0, 0, 0])
    special = [
        (p0, p1, np.array([0.5, 0.3, 0]), np.array([3.0, 0.3, 1e-12])),
        (p0, p1, np.array([1.0, 0, 0]), np.array([4.0, 0, 0])),
        (p0, p1, np.array([1.0, -1, 0]), np.array([1.0, 1, 0])),
        (p0, p1, np.array([2.0, 0, 0]), np.array([3.0, 1, 1])),
        (p0, p1, np.array([-1.0, 0.2, 0.1]), np.array([-3.0, 0.5, 0.1])),
    ]
    for a, b_, c, d_ in special:
        d = segment_distance(a, b_, c, d_)
        worst = max(worst, abs(d - brute_segment_distance(a, b_, c, d_)))
    assert n == 1120
    assert worst < 1e-6, worst


def test_segment_box_distance_equals_brute_force() -> None:
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(300):
        p0, p1 = rng.normal(size=(2, 3)) * 2.0
        lo = rng.normal(size=3)
        hi = lo + rng.uniform(0.05, 1.5, 3)
        worst = max(worst, abs(segment_box_distance(p0, p1, lo, hi)
                               - brute_box_distance(p0, p1, lo, hi)))
    assert worst < 1e-6, worst


def _brute_inside_hull(ends: np.ndarray, pose: np.ndarray, platform: np.ndarray,
                       tri: Delaunay | None = None) -> np.ndarray:
    """Cables with a sample strictly inside the hull of the attachment points (Delaunay,
    platform frame): 2,001 samples over the part of the cable within the platform's
    diameter of its attachment point, the last micrometre excluded."""
    tri = Delaunay(platform) if tri is None else tri
    R = Rotation.from_euler("ZYX", pose[[5, 4, 3]]).as_matrix()
    reach = 2.0 * np.max(np.linalg.norm(platform - platform.mean(axis=0), axis=1))
    lengths = np.linalg.norm(ends[:, 3:] - ends[:, :3], axis=1)
    u = np.linspace(0.0, 1.0, 2001)
    t0 = np.clip(1.0 - reach / lengths, 0.0, 1.0)
    t1 = 1.0 - 1e-6 / lengths
    s = t0[:, None] + u[None, :] * (t1 - t0)[:, None]  # (m, 2001)
    pts = ends[:, None, :3] + s[:, :, None] * (ends[:, None, 3:] - ends[:, None, :3])
    local = (pts.reshape(-1, 3) - pose[:3]) @ R
    return np.any(tri.find_simplex(local).reshape(len(ends), -1) >= 0, axis=1)


def test_cable_through_platform_equals_delaunay_check() -> None:
    """Random box-like platforms and poses: the clipped hull test = the Delaunay test."""
    rng = np.random.default_rng(4)
    agree = hits = 0
    for _ in range(150):
        base = rng.uniform([-4, -3, 0], [4, 3, 5], (8, 3))
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)],
                           dtype=float) * rng.uniform(0.2, 0.8, 3)
        platform = corners + rng.normal(scale=0.02, size=corners.shape)
        model = InterferenceModel(base, platform)
        pose = np.concatenate([rng.uniform([-1, -1, 1.5], [1, 1, 3.5]), rng.uniform(-1.5, 1.5, 3)])
        ends = cable_segments(pose, model)
        brute = _brute_inside_hull(ends, pose, platform)
        ours = {i for kind, i, _ in collisions_at(pose, model) if kind == "cable-platform"}
        agree += all((i in ours) == bool(brute[i]) for i in range(8))
        hits += int(brute.any())
        code = int(interference_of_poses(pose[None], model).code[0])
        assert bool(code & CABLE_PLATFORM) == bool(brute.any())
    assert agree == 150
    assert 20 < hits < 140  # both verdicts occur


def test_flat_platform_has_no_hull_check() -> None:
    base = np.array([[x, y, z] for z in (0.0, 2.0) for x, y in ((-2, 1.5), (2, 1.5), (2, -1.5),
                                                              (-2, -1.5))])
    platform = np.array([[x, y, 0.0] for x, y in ((-0.06, 0.06), (0.06, 0.06), (0.06, -0.06),
                                                  (-0.06, -0.06))] * 2)
    model = InterferenceModel(base, platform)
    assert model.hull_normals.shape == (0, 3)
    # the two cables of each platform point share it: skipped
    assert model.skip[0, 4] and model.skip[1, 5] and not model.skip[0, 1]


SPHERE = "{type: sphere, center: [0.5, -1.0, 2.0], radius: 0.3}"
BOX = "{type: box, min: [-3.0, 1.5, 3.0], max: [-1.5, 2.5, 3.6]}"


def _ipanema2_with(tmp_path: Path, diameter: float, sphere: str = SPHERE,
                   box: str = BOX) -> Path:
    text = IPANEMA2.read_text().replace(
        "  tension: {min: 0.0, max: 200.0}",
        f"  tension: {{min: 0.0, max: 200.0}}\n  cable_diameter: {diameter}")
    text += f"environment:\n  obstacles:\n    - {sphere}\n    - {box}\n"
    path = tmp_path / "ipanema2-obstacles.yaml"
    path.write_text(text)
    return path


def brute_map(model: InterferenceModel, poses: np.ndarray, platform: np.ndarray
              ) -> np.ndarray:
    """Codes by brute force: sampled distances with a rigorous sampling bound (half the
    sample spacing of both segments), refined by L-BFGS-B only where the samples cannot
    decide; Delaunay for the platform; the obstacles likewise."""
    out = np.zeros(len(poses), dtype=np.int8)
    n = 101
    s = np.linspace(0.0, 1.0, n)
    d = model.diameter
    tri = Delaunay(platform)
    iu, ju = np.triu_indices(8, 1)
    checked = ~model.skip[iu, ju]
    iu, ju = iu[checked], ju[checked]
    c, r = model.spheres[0, :3], model.spheres[0, 3]
    lo, hi = model.boxes[0, :3], model.boxes[0, 3:]
    for k, pose in enumerate(poses):
        ends = cable_segments(pose, model)
        pts = ends[:, None, :3] + s[None, :, None] * (ends[:, None, 3:] - ends[:, None, :3])
        lengths = np.linalg.norm(ends[:, 3:] - ends[:, :3], axis=1)
        diff = pts[iu][:, :, None, :] - pts[ju][:, None, :, :]
        D2 = np.einsum("qabk,qabk->qab", diff, diff).reshape(len(iu), -1)
        best = np.argmin(D2, axis=1)
        D = np.sqrt(D2[np.arange(len(iu)), best])
        bound = (lengths[iu] + lengths[ju]) / (2 * (n - 1))
        if np.any(D <= d):
            out[k] |= CABLE_CABLE
        else:
            for q in np.flatnonzero(D - bound <= d):
                i, j = iu[q], ju[q]
                a, b = np.unravel_index(best[q], (n, n))
                if refine_pair(ends[i, :3], ends[i, 3:], ends[j, :3], ends[j, 3:], s[a],
                               s[b]) <= d:
                    out[k] |= CABLE_CABLE
                    break
        if _brute_inside_hull(ends, pose, platform, tri).any():
            out[k] |= CABLE_PLATFORM
        # sampled distances are upper bounds; minus half a spacing, lower bounds
        ds = np.linalg.norm(pts - c, axis=2).min(axis=1)
        db = np.linalg.norm(pts - np.clip(pts, lo, hi), axis=2).min(axis=1)
        half = lengths / (2 * (n - 1))
        if np.any(ds <= r + d / 2) or np.any(db <= d / 2):
            out[k] |= CABLE_OBSTACLE
        else:
            for i in range(8):
                if (ds[i] - half[i] <= r + d / 2 and brute_segment_distance(
                        ends[i, :3], ends[i, 3:], c, c) <= r + d / 2) or (
                        db[i] - half[i] <= d / 2 and brute_box_distance(
                            ends[i, :3], ends[i, 3:], lo, hi) <= d / 2):
                    out[k] |= CABLE_OBSTACLE
                    break
    return out


def test_interference_map_of_ipanema2_equals_brute_force(tmp_path: Path) -> None:
    """IPAnema 2 (shipped), 5 cm cables, a sphere and a box, tilted by (0.3, -0.3, 0.1) rad,
    on a 0.8 m nodes grid of its workspace bounds (11 x 10 x 8 = 880 poses): the
    map's codes equal the brute-force codes at every pose, and every kind of failure
    occurs."""
    from cdpr_cli.workspace.grid import build_grid, compute_map
    from cdpr_cli.workspace.robot import WorkspaceRobot

    sc = load_scenario(_ipanema2_with(tmp_path, 0.05)).model
    model = InterferenceModel.from_scenario(sc)
    assert model.diameter == 0.05 and model.obstacle_ids == (0, 1)
    grid = build_grid(sc.workspace.bounds.min, sc.workspace.bounds.max, 0.8, "nodes")
    wmap = compute_map(WorkspaceRobot.from_scenario(sc), grid, [(0.3, -0.3, 0.1)],
                       criterion="interference_free", interference=model)
    poses = np.column_stack([grid.positions(np.arange(grid.n_points)),
                             np.tile([0.3, -0.3, 0.1], (grid.n_points, 1))])
    brute = brute_map(model, poses, model.platform)
    codes = wmap.interference.reshape(-1)
    assert grid.n_points == 880
    assert np.array_equal(codes, brute), np.flatnonzero(codes != brute)[:10]
    for bit in (CABLE_CABLE, CABLE_PLATFORM, CABLE_OBSTACLE):
        assert np.count_nonzero(codes & bit) > 10
    assert np.count_nonzero(codes == 0) > 100
    np.testing.assert_array_equal(wmap.feasible.reshape(-1), brute == 0)


def test_combined_criterion_marks_which_constraint_fails(tmp_path: Path) -> None:
    from cdpr_cli.workspace.grid import WRENCH_FAILS, build_grid, compute_map
    from cdpr_cli.workspace.robot import WorkspaceRobot

    sc = load_scenario(_ipanema2_with(tmp_path, 0.05)).model
    robot = WorkspaceRobot.from_scenario(sc)
    grid = build_grid(sc.workspace.bounds.min, sc.workspace.bounds.max, 0.5)
    o = [(0.3, -0.3, 0.1)]
    model = InterferenceModel.from_scenario(sc)
    both = compute_map(robot, grid, o, criterion="wrench_feasible+interference_free",
                       interference=model)
    wf = compute_map(robot, grid, o, criterion="wrench_feasible")
    inf = compute_map(robot, grid, o, criterion="interference_free", interference=model)
    np.testing.assert_array_equal(both.feasible, wf.feasible & inf.feasible)
    np.testing.assert_array_equal(both.margin, wf.margin)
    np.testing.assert_array_equal((both.fails & WRENCH_FAILS) != 0, ~wf.feasible)
    np.testing.assert_array_equal(both.fails & 7, inf.interference)
    assert np.any(wf.feasible & ~inf.feasible) and np.any(~wf.feasible & inf.feasible)


def test_path_interference_counts_colliding_samples(tmp_path: Path) -> None:
    sc = load_scenario(_ipanema2_with(tmp_path, 0.05)).model
    model = InterferenceModel.from_scenario(sc)
    t = np.linspace(0, 1, 400)
    poses = np.column_stack([np.linspace(-3, 3, 400), np.zeros(400), np.full(400, 2.5),
                             0.3 * np.sin(2 * np.pi * t), np.full(400, -0.3), np.zeros(400)])
    res = path_interference(poses, model)
    assert res.min_distance.shape == (400,)
    assert res.n_colliding == int(np.count_nonzero(res.code))
    assert 0 < res.n_colliding < 400
    for k in range(0, 400, 37):
        ends = cable_segments(poses[k], model)
        i, j = res.pair[k]
        brute = min(brute_segment_distance(ends[a, :3], ends[a, 3:], ends[b, :3], ends[b, 3:])
                    for a in range(8) for b in range(a + 1, 8) if not model.skip[a, b])
        assert abs(res.min_distance[k] - brute) < 1e-6
        assert abs(res.min_distance[k] - brute_segment_distance(
            ends[i, :3], ends[i, 3:], ends[j, :3], ends[j, 3:])) < 1e-6


def test_preflight_warns_with_time_and_cables(tmp_path: Path) -> None:
    from cdpr_cli.workspace.preflight import check_interference

    path = _ipanema2_with(tmp_path, 0.006, "{type: sphere, center: [0, 0, 0], radius: 0.2}",
                          "{type: box, min: [-2.5, 2.0, 3.0], max: [-1.5, 2.5, 3.5]}")
    found = check_interference(load_scenario(path))
    assert len(found) == 1
    msg = found[0].message
    # the path runs from y = 0.5 to 2 m in 5 s: cable 0 reaches the box on the way
    assert "first at t = 2.112 s" in msg and "cable 0 on obstacle 1" in msg
    assert found[0].path == "trajectory.0"
    clean = load_scenario(IPANEMA2)
    assert check_interference(clean) == []


@pytest.mark.parametrize("text, message", [
    ("robot.cable_diameter=-0.1", "must be >= 0"),
    ("workspace.criterion=wrench_feasible+wrench_closure", "combines two"),
    ("workspace.criterion=interference", "unknown criterion"),
])
def test_bad_input_is_a_located_error(text: str, message: str) -> None:
    from cdpr_cli.errors import ScenarioError

    with pytest.raises(ScenarioError) as info:
        load_scenario(IPANEMA2, overrides=[text])
    assert message in str(info.value)


def test_preflight_is_opt_in_and_case1_cables_cross() -> None:
    """Without a diameter or obstacles the preflight stays silent; the check itself finds
    that case 1's cables 1 and 2 cross exactly at its initial pose (x = 1 m)."""
    from cdpr_cli.workspace.preflight import check_interference

    case1 = load_scenario(ROOT / "scenarios" / "case1.yaml")
    assert check_interference(case1) == []
    model = InterferenceModel.from_scenario(case1.model)
    pose = np.array(case1.model.initial.pose)
    ends = cable_segments(pose, model)
    assert brute_segment_distance(ends[1, :3], ends[1, 3:], ends[2, :3], ends[2, 3:]) < 1e-9
    assert ("cable-cable", 1, 2) in collisions_at(pose, model)
    warned = check_interference(load_scenario(ROOT / "scenarios" / "case1.yaml",
                                              overrides=["robot.cable_diameter=0.001"]))
    assert len(warned) == 1 and "cables 1 and 2" in warned[0].message
