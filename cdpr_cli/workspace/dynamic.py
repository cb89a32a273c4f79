"""Dynamic-feasible workspace (``cdpr workspace --criterion dynamic_feasible``).

A pose is *dynamic-feasible* when, for every corner ``(v, a)`` of a velocity box
``[-dv, dv]`` (m/s, rad/s) and an acceleration box ``[-da, da]`` (m/s^2, rad/s^2), the
inverse-dynamics wrench

    ``U = A a + Q(v) v - P``        (inertial, Coriolis/gyroscopic and gravity terms)

of :mod:`cdpr_cli.model.dynamics` (through :func:`cdpr_cli.workspace.path.required_wrenches`,
the wrench of ``cdpr workspace --path``; with the centre of mass off the origin, the
pose-dependent terms of ``com_required_wrenches``), plus the ``wrench_box``, can be
produced with the tensions within their bounds. The map's value is the smallest
capacity margin (N, moments divided by L) over the corners.

Conventions are the simulator's: ``v[3:6]`` and ``a[3:6]`` are the Euler-angle rates
and their derivatives, taken as the angular velocity and acceleration as in the
paper's model, and ``A``, ``Q`` use the inertia as given.

Exactness. For a fixed velocity, ``U`` is affine in the acceleration, so the required
set is the convex hull of its corner images, and the available wrench set is convex:
all acceleration corners feasible means every acceleration in the box is. The velocity
enters through the quadratic gyroscopic term ``omega x (T omega)`` (and ``omega x (omega
x r)`` with an offset centre of mass), so only the velocity box's corners are checked,
as the criterion says; interior velocities are not covered in general. The
translational velocity does not enter ``U`` at all.

Fewer corners, same verdict. The capacity-margin kernel takes a box of half-widths
around a centre, so terms that map the acceleration box onto a box are folded into
it rather than enumerated: ``m a[:3]`` (forces) always, and ``T a[3:6]`` when T is
diagonal and the centre of mass is at the origin. The remaining corners are
enumerated: angular velocity corners (up to 8) times angular acceleration corners (up
to 8). With the centre of mass off the origin, ``m a[:3]`` also has a moment about the
origin, so the wrenches are taken about the centre of mass instead (the robot's
platform points and poses shifted to it, moments ``M_O - r x F``): a linear change of
wrench coordinates, which leaves the verdict unchanged but gives the margin's moments
about the centre of mass. With a ``wrench_box`` and an offset centre of mass every
acceleration corner is enumerated (up to 64 x 8).

Catenary cables (``robot.cable_model: catenary``). Each corner's wrench is checked as
the sag-aware ``wrench_feasible`` checks the static one (:mod:`cdpr_cli.workspace.sag`):
the tensions that produce that corner's wrench and the sagging cables' directions are
iterated to their fixed point, and the margin of the folded box is taken through that
fixed point's wrench matrix (the box's own corners lean the cables a little
differently: second order for small boxes). A heavier corner wrench tightens the
cables, so each corner has its own directions. The anchor tensions must stay below the
bounds too, and a corner whose fixed point does not converge counts as infeasible.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdpr_cli.workspace.margin import MarginResult, capacity_margin
from cdpr_cli.workspace.oracle import box_corners
from cdpr_cli.workspace.robot import WorkspaceRobot

FloatArray = NDArray[np.float64]


def _half(values: ArrayLike | None, name: str) -> FloatArray:
    if values is None:
        return np.zeros(6)
    arr = np.asarray(values, dtype=np.float64).reshape(-1)
    if arr.shape != (6,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name} must be 6 finite half-widths >= 0, got {values!r}")
    return arr


@dataclass(frozen=True)
class DynamicBoxes:
    """Velocity and acceleration boxes, centred on zero.

    Attributes
    ----------
    velocity : (6,) array
        Half-widths, m/s and rad/s.
    acceleration : (6,) array
        Half-widths, m/s^2 and rad/s^2.
    """

    velocity: FloatArray | None = None
    acceleration: FloatArray | None = None
    _v: FloatArray = field(init=False, repr=False)
    _a: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_v", _half(self.velocity, "velocity box"))
        object.__setattr__(self, "_a", _half(self.acceleration, "acceleration box"))

    def plan_inputs(self) -> tuple[FloatArray, FloatArray]:
        """The velocity and acceleration half-widths (6,), (6,) as given (zeros if None)."""
        return self._v.copy(), self._a.copy()

    def plan(self, robot: WorkspaceRobot, half_widths: ArrayLike | None = None
             ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Velocity corners (Cv, 6), acceleration corners (Ca, 6) to enumerate, and the
        half-widths (6,) of the required box (the wrench box plus what folds into it)."""
        h = np.zeros(6) if half_widths is None else np.abs(np.asarray(half_widths, float))
        v_half = np.zeros(6)
        v_half[3:] = self._v[3:]  # translational velocity does not enter U
        a_half = self._a.copy()
        box = h.copy()
        if not robot.com_offset or not np.any(h):  # about the centre of mass if offset
            box[:3] += robot.mass * a_half[:3]
            a_half[:3] = 0.0
            T = robot.inertia
            if not robot.com_offset and not np.any(T - np.diag(np.diag(T))):
                box[3:] += np.diag(T) * a_half[3:]
                a_half[3:] = 0.0
        return box_corners(np.zeros(6), v_half), box_corners(np.zeros(6), a_half), box

    def n_corners(self, robot: WorkspaceRobot) -> int:
        """Capacity-margin evaluations per pose."""
        v, a, _ = self.plan(robot)
        return int(v.shape[0] * a.shape[0])

    def margin(self, poses: ArrayLike, robot: WorkspaceRobot,
               half_widths: ArrayLike | None = None) -> MarginResult:
        """Smallest capacity margin (N, scaled) over the corners, per pose (N, 6); on
        catenary cables a :class:`~cdpr_cli.workspace.sag.SagMargin` (converged: at every
        corner; sag and lean: the largest over the corners)."""
        from cdpr_cli.workspace.path import required_wrenches
        from cdpr_cli.workspace.sag import SagMargin, sag_capacity_margin

        P = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 6))
        n = P.shape[0]
        v_corners, a_corners, box = self.plan(robot, half_widths)
        h = np.zeros(6) if half_widths is None else np.asarray(half_widths, float)
        about_com = robot.com_offset and not np.any(h)
        if robot.sags and about_com:
            raise ValueError("dynamic_feasible on catenary cables with the centre of mass "
                             "off the platform origin is not modelled")
        kernel_robot, kernel_poses, arm = robot, P, np.zeros((n, 3))
        if about_com:
            kernel_robot, kernel_poses, arm = _about_com(robot, P)
        margin = np.full(n, np.inf)
        rank = np.zeros(n, dtype=np.bool_)
        converged = np.ones(n, dtype=np.bool_)
        sag, lean = np.zeros(n), np.zeros(n)
        for v in v_corners:
            for a in a_corners:
                U = required_wrenches(robot, np.broadcast_to(v, (n, 6)),
                                      np.broadcast_to(a, (n, 6)), pose=P)
                if about_com:
                    U = U.copy()
                    U[:, 3:] -= np.cross(arm, U[:, :3])  # M_G = M_O - r x F
                if robot.sags:  # the sagging cables' directions at this corner's tensions
                    sres = sag_capacity_margin(P, robot, U, box)
                    converged &= sres.converged
                    sag, lean = np.maximum(sag, sres.sag_max), np.maximum(lean, sres.lean_max)
                    res: MarginResult = sres
                else:
                    res = capacity_margin(kernel_poses, kernel_robot, U, box)
                margin = np.minimum(margin, res.margin)
                rank |= res.rank_deficient
        if robot.sags:
            return SagMargin(margin, rank, robot.moment_length, sag, lean, converged)
        return MarginResult(margin, rank, robot.moment_length)


def _about_com(robot: WorkspaceRobot, poses: FloatArray
               ) -> tuple[WorkspaceRobot, FloatArray, FloatArray]:
    """The robot with its platform frame moved to the centre of mass, the poses of that
    frame, and the world arm ``r = R c`` (N, 3) of each pose."""
    from cdpr_cli.model.geometry import rotation_matrix

    angles, inverse = np.unique(poses[:, 3:6], axis=0, return_inverse=True)
    arms = np.array([rotation_matrix(a) @ robot.com for a in angles]).reshape(-1, 3)
    arm = arms[np.asarray(inverse).reshape(-1)]
    shifted = WorkspaceRobot(
        base=robot.base, platform=robot.platform - robot.com, tension_min=robot.tension_min,
        tension_max=robot.tension_max, mass=robot.mass, inertia=robot.inertia,
        gravity=robot.gravity, moment_length=robot.moment_length, pulleys=robot.pulleys)
    moved = poses.copy()
    moved[:, :3] += arm
    return shifted, np.ascontiguousarray(moved), np.ascontiguousarray(arm)
