"""Kinematics of a scenario's robot: ``cdpr.kinematics.ik`` and ``cdpr.kinematics.fk``.

The robot (base points C_i in the world frame, platform points D_i,s in the platform
frame, swivel pulleys) is taken from a :class:`~cdpr_cli.api.Scenario`. A pose is
``X = [x, y, z, phi_x, phi_y, phi_z]``: the platform reference point in the world frame
(m) and the Euler angles of ``R = Rz Ry Rx`` (rad). These are the numbers ``cdpr
kinematics --pose`` / ``--lengths`` prints.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import ArrayLike, NDArray

    from cdpr_cli.api import Scenario

    FloatArray = NDArray[np.float64]

__all__ = ["FK", "IK", "fk", "ik"]


@dataclass(frozen=True, eq=False)
class IK:
    """Inverse kinematics of one pose.

    Attributes
    ----------
    lengths : ndarray, shape (m,)
        Cable lengths, m (with the arcs wrapped on the pulleys, when the robot has any).
    unit_vectors : ndarray, shape (m, 3)
        ``u_i``, unit vector from the platform attachment towards the base (or pulley)
        point, world frame.
    W : ndarray, shape (6, m)
        Wrench matrix ``[u; rho]``: the wrench (N, N m, world frame) per N of tension.
    jacobian : ndarray, shape (m, 6)
        ``dl/dX``, cable lengths against the pose with Euler angles (1 and m/rad).
    """

    lengths: FloatArray
    unit_vectors: FloatArray
    W: FloatArray
    jacobian: FloatArray


@dataclass(frozen=True, eq=False)
class FK:
    """Forward kinematics of one set of cable lengths.

    Attributes
    ----------
    pose : ndarray, shape (6,)
        Pose whose lengths match (m, rad); the last accepted iterate when not converged.
    status : str
        ``"converged"``, ``"inconsistent"`` (no pose has these lengths), ``"max_iter"``
        or ``"singular"``.
    iterations : int
        Gauss-Newton iterations done.
    residual : float
        ``max_i |l_i(pose) - L_i|``, m.
    """

    pose: FloatArray
    status: str
    iterations: int
    residual: float

    @property
    def converged(self) -> bool:
        """Whether the solve converged."""
        return self.status == "converged"


def _robot(scenario: Scenario | str | os.PathLike[str]) -> dict[str, Any]:
    from cdpr_cli.api import _loaded
    from cdpr_cli.model.robot import pulley_array, robot_arrays

    model = _loaded(scenario).model
    robot = robot_arrays(model)
    robot["pulleys"] = pulley_array(model)
    robot["initial"] = list(model.initial.pose)
    robot["motion"] = model.robot.motion.pattern()
    return robot


def _vector(value: ArrayLike, n: int, what: str) -> FloatArray:
    import numpy as np

    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (n,):
        raise ValueError(f"{what}: expected {n} values, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what}: values must be finite")
    return arr


def ik(scenario: Scenario | str | os.PathLike[str], pose: ArrayLike) -> IK:
    """Cable lengths, unit vectors, wrench matrix and Jacobian at ``pose``.

    Parameters
    ----------
    scenario : Scenario or path
        Its robot is used.
    pose : array, shape (6,)
        ``[x, y, z, phi_x, phi_y, phi_z]``, m and rad.

    Returns
    -------
    IK

    Raises
    ------
    ValueError
        ``pose`` is not 6 finite numbers.
    """
    from cdpr_cli.model.kinematics import inverse_kinematics

    robot = _robot(scenario)
    res = inverse_kinematics(_vector(pose, 6, "pose"), robot["base_points"],
                             robot["platform_points"], robot["pulleys"])
    return IK(res.lengths, res.unit_vectors, res.W, res.jacobian)


def fk(scenario: Scenario | str | os.PathLike[str], lengths: ArrayLike,
       guess: ArrayLike | None = None, *, tolerance: float | None = None) -> FK:
    """The pose whose cable lengths are ``lengths`` (Gauss-Newton from ``guess``).

    Parameters
    ----------
    scenario : Scenario or path
        Its robot is used.
    lengths : array, shape (m,)
        Cable lengths, m.
    guess : array, shape (6,), optional
        Starting pose, m and rad (default: the scenario's ``initial.pose``); with a
        ``robot.motion`` other than ``3R3T`` its n free coordinates (the others are held).
    tolerance : float, optional
        Largest length residual ``max_i |l_i(pose) - L_i|`` accepted as converged, m
        (``cdpr kinematics --tolerance``; default 1e-9 m).

    Returns
    -------
    FK
        Never raises on lengths no pose has: ``status`` says whether it converged.

    Raises
    ------
    ValueError
        ``lengths`` or ``guess`` of the wrong size, or not finite, or a ``tolerance``
        that is not a positive length.
    """
    from cdpr_cli.model.kinematics import DEFAULT_RESIDUAL_TOL, forward_kinematics

    tolerance = DEFAULT_RESIDUAL_TOL if tolerance is None else float(tolerance)
    robot = _robot(scenario)
    m = robot["base_points"].shape[0]
    motion = robot["motion"]
    if guess is None:
        start = _vector(robot["initial"], 6, "guess")
    elif motion.is_spatial:
        start = _vector(guess, 6, "guess")
    else:  # the pattern's n free coordinates, the locked ones at their held values
        start = _vector(motion.expand(tuple(_vector(guess, motion.n, "guess"))), 6, "guess")
    if not 0.0 < tolerance < float("inf"):
        raise ValueError(f"tolerance: a length in metres > 0, got {tolerance!r}")
    res = forward_kinematics(_vector(lengths, m, "lengths"), robot["base_points"],
                             robot["platform_points"], start, pulleys=robot["pulleys"],
                             residual_tol=tolerance, free=motion.free)
    return FK(res.pose, res.status_name, int(res.iterations), float(res.residual))
