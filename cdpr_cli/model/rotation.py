"""The rotation of eq. (4), ``R = Rz(phi_z) Ry(phi_y) Rx(phi_x)``, written once.

Plain arithmetic on the cosines and sines of the three angles, so that one formula serves
floats (scenario validation, which loads no numpy), NumPy arrays (many poses at once, the
animation) and compiled kernels (:func:`cdpr_cli.model.geometry.rotation_into` compiles
it). ``R`` maps platform-frame vectors to the world frame.
"""

from __future__ import annotations

from typing import Any


def rzyx_entries(cx: Any, sx: Any, cy: Any, sy: Any, cz: Any, sz: Any
                 ) -> tuple[tuple[Any, Any, Any], tuple[Any, Any, Any], tuple[Any, Any, Any]]:
    """The rows of ``R`` from ``cos``/``sin`` of ``phi_x``, ``phi_y``, ``phi_z``."""
    return ((cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx),
            (sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx),
            (-sy, cy * sx, cy * cx))
