"""The steps of the patterns that free at most one rotation (``3T``, ``2T``: point_kernel;
``1R2T``: planar_kernel) against outside oracles: MuJoCo (a body on slide joints, and a
hinge, pulled by spatial tendons), the parabola of a mass pulled along its cable, and the
energy of constant tensions (conservative forces); and against the general restricted
step they replace, bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cdpr_cli.model.geometry import cable_lengths_pulley, pulley_table
from cdpr_cli.model.motion import pattern
from cdpr_cli.plant import fixed_axis, restricted
from cdpr_cli.plant.base import Plant

# a 2 kg head in a 4 m x 4 m x 3 m frame, hung from the top corners, with attachment
# points off its centre (a translating platform of some size, not a point)
BASE = np.array([[0.0, 0.0, 3.0], [4.0, 0.0, 3.0], [4.0, 4.0, 3.0], [0.0, 4.0, 3.0]])
PLATFORM = np.array([[-0.1, -0.1, 0.05], [0.1, -0.1, 0.05], [0.1, 0.1, 0.05],
                     [-0.1, 0.1, 0.05]])
MASS = 2.0
INERTIA = np.diag([0.01, 0.02, 0.03])
G = np.array([0.0, 0.0, -9.81])


def _plant(base: np.ndarray = BASE, platform: np.ndarray = PLATFORM,
           pulleys: np.ndarray | None = None, gravity: np.ndarray = G) -> Plant:
    return Plant(MASS, INERTIA, np.linalg.inv(INERTIA), gravity, base, platform,
                 np.zeros((0, 7)) if pulleys is None else pulleys, np.zeros(3), 0)


def _tensions(t: float) -> np.ndarray:
    return 6.0 + 2.0 * np.sin(2 * np.pi * np.array([0.7, 1.1, 1.3, 1.7]) * t + [0, 1, 2, 3])


def _f(v: np.ndarray) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(v))


AXES = ("1 0 0", "0 1 0", "0 0 1")


def _mjcf(dt: float, free: tuple[int, ...] = (0, 1, 2)) -> str:
    """A body on a slide joint per free translation and a hinge per free angle (at most
    one: the order of MuJoCo's joints is then that of the free coordinates)."""
    sites_c = "".join(f'<site name="C{i}" pos="{_f(BASE[i])}"/>' for i in range(4))
    sites_d = "".join(f'<site name="D{i}" pos="{_f(PLATFORM[i])}"/>' for i in range(4))
    tendons = "".join(f'<spatial name="t{i}"><site site="C{i}"/><site site="D{i}"/>'
                      "</spatial>" for i in range(4))
    motors = "".join(f'<motor tendon="t{i}" gear="1" ctrllimited="false"/>' for i in range(4))
    joints = "".join(f'<joint name="q{a}" type="{"slide" if a < 3 else "hinge"}" '
                     f'axis="{AXES[a % 3]}"/>' for a in free)
    return (f'<mujoco><option timestep="{dt!r}" integrator="RK4" gravity="{_f(G)}"/>'
            f'<worldbody>{sites_c}<body name="p">{joints}'
            f'<inertial pos="0 0 0" mass="{MASS!r}" diaginertia="{_f(np.diag(INERTIA))}"/>'
            f"{sites_d}</body></worldbody><tendon>{tendons}</tendon>"
            f"<actuator>{motors}</actuator></mujoco>")


def test_translating_platform_matches_mujoco_on_three_slide_joints() -> None:
    mujoco = pytest.importorskip("mujoco")
    dt, substeps, periods = 1e-3, 4, 400
    model = mujoco.MjModel.from_xml_string(_mjcf(dt / substeps))
    data = mujoco.MjData(model)
    plant, wk = _plant(), fixed_axis.make_point_work((0, 1, 2))
    X = np.array([2.2, 1.9, 1.5, 0.0, 0.0, 0.0])
    V = np.array([0.3, -0.2, 0.1, 0.0, 0.0, 0.0])
    data.qpos[:], data.qvel[:] = X[:3], V[:3]
    worst = 0.0
    for k in range(periods):
        tau = _tensions(k * dt)
        fixed_axis.point_kernel(plant, 0, X, V, tau, np.zeros(6), dt, substeps, wk)
        data.ctrl[:] = -tau  # a positive actuator force lengthens a tendon; a cable pulls
        for _ in range(substeps):
            mujoco.mj_step(model, data)
        ours = np.concatenate([X[:3], V[:3]])
        worst = max(worst, float(np.max(np.abs(ours - np.concatenate([data.qpos, data.qvel])))))
        assert np.all(X[3:] == 0.0) and np.all(V[3:] == 0.0)
    assert worst < 1e-12, worst
    assert np.linalg.norm(X[:3] - [2.2, 1.9, 1.5]) > 0.1  # it moved


def test_mass_pulled_along_its_cable_follows_the_parabola() -> None:
    """One cable straight above the mass, a constant tension and a vertical disturbance:
    the mass stays on the cable's line and ``z(t) = z0 + v0 t + (tau / m + F / m - g) t^2 / 2``
    (RK4 is exact for a constant acceleration)."""
    base = np.array([[0.5, -0.3, 10.0], [0.5, -0.3, 10.0]])
    platform = np.zeros((2, 3))
    plant, wk = _plant(base, platform), fixed_axis.make_point_work((0, 1, 2))
    tau, H = np.array([7.0, 5.5]), np.array([0.0, 0.0, -1.5, 0.0, 0.0, 0.0])
    X = np.array([0.5, -0.3, 1.0, 0.0, 0.0, 0.0])
    V = np.array([0.0, 0.0, 0.4, 0.0, 0.0, 0.0])
    dt, a = 0.01, (tau.sum() + H[2]) / MASS + G[2]
    for k in range(1, 101):
        fixed_axis.point_kernel(plant, 0, X, V, tau, H, dt, 1, wk)
        t = k * dt
        assert X[2] == pytest.approx(1.0 + 0.4 * t + 0.5 * a * t * t, rel=1e-13, abs=1e-13)
        assert V[2] == pytest.approx(0.4 + a * t, rel=1e-13, abs=1e-13)
        assert X[0] == 0.5 and X[1] == -0.3 and V[0] == 0.0 and V[1] == 0.0


@pytest.mark.parametrize("pulleys", [False, True])
def test_constant_tensions_keep_the_energy(pulleys: bool) -> None:
    """Constant tensions are conservative (each cable's force is ``-tau grad L``, with a
    pulley's wrapped arc counted in ``L``), so ``m v^2 / 2 + sum tau L - m g . x`` is
    constant up to RK4's error."""
    table = (pulley_table([0.05, 0.04, 0.06, 0.05], [[0, 0, 1], [0, 0, 1], [1, 0, 0],
                                                     [0, 1, 0]], BASE) if pulleys else None)
    plant, wk = _plant(pulleys=table), fixed_axis.make_point_work((0, 1, 2))
    tau = np.array([7.0, 5.0, 8.0, 6.0])
    X = np.array([2.2, 1.9, 1.5, 0.0, 0.0, 0.0])
    V = np.array([0.5, -0.3, 0.2, 0.0, 0.0, 0.0])

    def energy() -> float:
        L = cable_lengths_pulley(X, BASE, PLATFORM, table)
        return float(0.5 * MASS * V[:3] @ V[:3] + tau @ L - MASS * G @ X[:3])

    e0, travel = energy(), 0.0
    for _ in range(2000):
        x = X[:3].copy()
        fixed_axis.point_kernel(plant, 0, X, V, tau, np.zeros(6), 1e-3, 2, wk)
        travel += float(np.linalg.norm(X[:3] - x))
        assert abs(energy() - e0) < 1e-12 * abs(e0)
    assert travel > 0.5


@pytest.mark.parametrize(("name", "plane"), [("3T", ""), ("2T", "xz"), ("2T", "xy"),
                                             ("2T", "yz")])
@pytest.mark.parametrize("pulleys", [False, True])
def test_point_step_is_the_restricted_step_bit_for_bit(name: str, plane: str,
                                                       pulleys: bool) -> None:
    """With every rotation locked the general restricted step computes the same force rows
    with the same operations: the shortcut changes no bit."""
    p = pattern(name, plane, offset=1.4)
    table = (pulley_table([0.05, 0.0, 0.06, 0.05], [[0, 0, 1], [0, 0, 1], [1, 0, 0],
                                                    [0, 1, 0]], BASE) if pulleys else None)
    plant = _plant(pulleys=table, gravity=np.where(np.isin([0, 1, 2], p.free), G, 0.0))
    wp, wr = fixed_axis.make_point_work(p.free), restricted.make_work(4, *restricted.tables(p.free,
                                                                                  INERTIA))
    X0 = np.array(p.expand([2.1, 1.8, 1.6][:p.n]))
    V0 = np.array(p.expand([0.3, -0.2, 0.1][:p.n], (0.0,) * 6))
    Xp, Vp, Xr, Vr = X0.copy(), V0.copy(), X0.copy(), V0.copy()
    rng = np.random.default_rng(3)
    for k in range(300):
        tau = _tensions(k * 1e-3)
        H = np.concatenate([rng.normal(size=3), np.zeros(3)])
        fixed_axis.point_kernel(plant, 0, Xp, Vp, tau, H, 1e-3, 1 + k % 3, wp)
        restricted.kernel(plant, 0, Xr, Vr, tau, H, 1e-3, 1 + k % 3, wr)
        assert np.array_equal(Xp, Xr) and np.array_equal(Vp, Vr), k
    assert np.all(Xp[[a for a in range(6) if a not in p.free]] == X0[[a for a in range(6)
                                                                    if a not in p.free]])


def test_point_work_refuses_a_free_rotation() -> None:
    with pytest.raises(ValueError, match="no rotation"):
        fixed_axis.make_point_work((0, 1, 5))


@pytest.mark.parametrize("plane", ["xy", "xz", "yz"])
def test_planar_platform_matches_mujoco_slides_and_hinge(plane: str) -> None:
    """1R2T in each plane (gravity along z acts in xz and yz; in xy the joint carries it):
    MuJoCo's slide, slide and hinge joints, RK4 at the same step."""
    mujoco = pytest.importorskip("mujoco")
    p = pattern("1R2T", plane, offset=1.5)
    dt, substeps, periods = 1e-3, 4, 400
    model = mujoco.MjModel.from_xml_string(_mjcf(dt / substeps, p.free))
    model.body_pos[1] = p.locked[:3]  # the body's frame on the plane; the slides move it
    data = mujoco.MjData(model)
    plant = _plant(gravity=np.where(np.isin([0, 1, 2], p.free), G, 0.0))
    wk = fixed_axis.make_planar_work(p.free, restricted.tables(p.free, INERTIA)[1])
    X = np.array(p.expand([2.1, 1.8, 0.2]))
    V = np.array(p.expand([0.3, -0.2, 0.8], (0.0,) * 6))
    X0 = X.copy()
    data.qpos[:], data.qvel[:] = p.reduce(X), p.reduce(V)
    locked = [a for a in range(6) if a not in p.free]
    worst = 0.0
    for k in range(periods):
        tau = _tensions(k * dt)
        fixed_axis.planar_kernel(plant, 0, X, V, tau, np.zeros(6), dt, substeps, wk)
        data.ctrl[:] = -tau
        for _ in range(substeps):
            mujoco.mj_step(model, data)
        ours = np.concatenate([p.reduce(X), p.reduce(V)])
        worst = max(worst, float(np.max(np.abs(ours - np.concatenate([data.qpos, data.qvel])))))
        assert np.all(X[locked] == X0[locked]) and np.all(V[locked] == 0.0)
    assert worst < 1e-12, worst
    assert abs(X[wk.axis] - 0.2) > 0.02 and np.linalg.norm(X[:3] - X0[:3]) > 0.05  # it moved


@pytest.mark.parametrize("pulleys", [False, True])
def test_planar_constant_tensions_keep_the_energy(pulleys: bool) -> None:
    """1R2T (xz): ``m v^2 / 2 + T_yy phi_dot^2 / 2 + sum tau L - m g . x`` is constant
    under constant tensions, up to RK4's error."""
    table = (pulley_table([0.05, 0.04, 0.06, 0.05], [[0, 0, 1], [0, 0, 1], [1, 0, 0],
                                                     [0, 1, 0]], BASE) if pulleys else None)
    p = pattern("1R2T", "xz", offset=1.9)
    plant = _plant(pulleys=table)
    wk = fixed_axis.make_planar_work(p.free, restricted.tables(p.free, INERTIA)[1])
    tau = np.array([7.0, 5.0, 8.0, 6.0])
    X = np.array(p.expand([2.2, 1.5, 0.1]))
    V = np.array(p.expand([0.5, 0.2, 1.5], (0.0,) * 6))

    def energy() -> float:
        L = cable_lengths_pulley(X, BASE, PLATFORM, table)
        return float(0.5 * MASS * V[:3] @ V[:3] + 0.5 * INERTIA[1, 1] * V[4] ** 2 + tau @ L
                     - MASS * G @ X[:3])

    e0, turned = energy(), 0.0
    for _ in range(2000):
        phi = X[4]
        fixed_axis.planar_kernel(plant, 0, X, V, tau, np.zeros(6), 1e-3, 2, wk)
        turned += abs(X[4] - phi)
        assert abs(energy() - e0) < 1e-12 * abs(e0)
    assert turned > 0.5


@pytest.mark.parametrize("plane", ["xy", "xz", "yz"])
@pytest.mark.parametrize("pulleys", [False, True])
def test_planar_step_is_the_restricted_step_bit_for_bit(plane: str, pulleys: bool) -> None:
    p = pattern("1R2T", plane, offset=1.4)
    table = (pulley_table([0.05, 0.0, 0.06, 0.05], [[0, 0, 1], [0, 0, 1], [1, 0, 0],
                                                    [0, 1, 0]], BASE) if pulleys else None)
    plant = _plant(pulleys=table, gravity=np.where(np.isin([0, 1, 2], p.free), G, 0.0))
    mask, rot_inv = restricted.tables(p.free, INERTIA)
    wp, wr = fixed_axis.make_planar_work(p.free, rot_inv), restricted.make_work(4, mask,
                                                                                rot_inv)
    X0 = np.array(p.expand([2.1, 1.8, 0.3]))
    V0 = np.array(p.expand([0.3, -0.2, 0.9], (0.0,) * 6))
    Xp, Vp, Xr, Vr = X0.copy(), V0.copy(), X0.copy(), V0.copy()
    rng = np.random.default_rng(4)
    for k in range(300):
        tau = _tensions(k * 1e-3)
        H = rng.normal(size=6)
        fixed_axis.planar_kernel(plant, 0, Xp, Vp, tau, H, 1e-3, 1 + k % 3, wp)
        restricted.kernel(plant, 0, Xr, Vr, tau, H, 1e-3, 1 + k % 3, wr)
        assert np.array_equal(Xp, Xr) and np.array_equal(Vp, Vr), k
    assert abs(Xp[wp.axis] - X0[wp.axis]) > 0.01


def test_planar_work_wants_one_rotation() -> None:
    with pytest.raises(ValueError, match="one rotation"):
        fixed_axis.make_planar_work((0, 1, 2), np.zeros((3, 3)))


SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.mark.parametrize(("name", "overrides", "step", "work"), [
    ("planar4", [], "fixed_axis:planar_kernel", fixed_axis.PlanarWork),
    ("planar4", ["simulation.model=rigid_body"], "fixed_axis:planar_kernel",
     fixed_axis.PlanarWork),
    ("point_xz", [], "fixed_axis:point_kernel", fixed_axis.PointWork),
    ("crane3t", ["simulation.model=rigid_body"], "fixed_axis:point_kernel",
     fixed_axis.PointWork),
    ("planar4", ["robot.platform.com=[0.01, 0.0, 0.0]"], "restricted:com_kernel",
     restricted.RestrictedComWork),
    ("spherical", [], "restricted:kernel", restricted.RestrictedWork),
    ("spherical", ["simulation.model=rigid_body"], "restricted:rigid_kernel",
     restricted.RestrictedRigidWork),
])
def test_run_plan_binds_the_step_its_scratch_is_made_for(name: str, overrides: list[str],
                                                         step: str, work: type) -> None:
    from cdpr_cli.plant.restricted import make_pattern_work
    from cdpr_cli.scenario.loader import load_scenario
    from cdpr_cli.sim.plan import build_plan

    plan = build_plan(load_scenario(SCENARIOS / f"{name}.yaml", overrides).model)
    assert plan.binding().step == "cdpr_cli.plant." + step
    wk = make_pattern_work(plan.dynamics.code, plan.cable_model.code,
                           len(plan.scenario.robot.cables), plan.motion.free, INERTIA,
                           plan.com_offset)
    assert type(wk) is work
