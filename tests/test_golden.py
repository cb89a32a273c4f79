"""Results do not change: every golden case (:mod:`tests.golden`) reproduces its recorded
series, bit for bit where the arithmetic is unchanged, else to 1e-12 relative.

"Relative" is to the series' largest value, and never tighter than 1e-12 in SI units: the
tracking errors and the sliding surface are differences of poses of order 1 m, so their
last bit is that of the pose (2.2e-16 m), whatever their own size. On the CoGiRo preset
(full inertia, offset centre of mass) a machine can give poses one bit away from the
record from the first samples on with the record's own code (seen after a change of the
installed libraries; whether NumPy's BLAS or another part rounds differently is not pinned
down), and the sliding surface, 1e-5 where it differs, then moves by 1.6e-11 of its value.
Arithmetic changed by an edit moves results by far more."""

from __future__ import annotations

import json

import numpy as np
import pytest
from golden import GOLDEN, cases, decimate, digest, simulate_case

RECORD = json.loads(GOLDEN.read_text())
RTOL = 1e-12


def test_every_case_is_recorded() -> None:
    assert sorted(RECORD) == sorted(cases())


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(cases()))
def test_case_reproduces_its_golden_series(name: str) -> None:
    rel, overrides = cases()[name]
    want = RECORD[name]
    info, arrays = simulate_case(rel, overrides)
    assert info == want["info"]
    assert sorted(arrays) == sorted(want["digest"])
    changed = [k for k, v in arrays.items() if digest(v) != want["digest"][k]]
    for key in changed:
        got = np.asarray(decimate(arrays[key]), dtype=np.float64)
        ref = np.asarray(want["decimated"][key], dtype=np.float64)
        assert got.shape == ref.shape, key
        scale = max(float(np.max(np.abs(ref), initial=0.0)), 1.0)
        np.testing.assert_allclose(got, ref, rtol=RTOL, atol=RTOL * scale, err_msg=key)
