"""``cdpr sweep`` and the report's 3-D viewer on motion patterns.

Oracles: a sweep's summary row equals the errors recomputed with NumPy from the case's
own results file (``max |X - X_d|`` and the RMS per free coordinate); its columns are the
pattern's coordinates only.
"""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from cdpr_cli.model.motion import COORDINATES

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def _cdpr(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=900)


@pytest.mark.slow
def test_sweep_of_a_planar_robot_names_its_columns_by_the_pattern(tmp_path: Path) -> None:
    out = tmp_path / "sw"
    r = _cdpr("sweep", str(SCENARIOS / "planar4.yaml"), "-p", "robot.platform.mass=5,10",
              "--set", "simulation.duration=1.0", "-o", str(out), "-j", "1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    dofs = ("x", "y", "phi_z")
    assert "| group | cases | failed | median rmse_x | median rmse_y | median rmse_phi_z |" \
        in r.stdout
    with open(out / "summary.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    head = list(rows[0])
    assert [c for c in head if c.startswith(("me_", "rmse_"))] == [
        *(f"me_{d}" for d in dofs), *(f"rmse_{d}" for d in dofs)]
    assert [row["robot.platform.mass"] for row in rows] == ["5", "10"]
    for row in rows:
        assert row["status"] == "complete"
        with h5py.File(out / row["file"]) as f:
            e = f["state/pose"][:] - f["reference/pose"][:]
            assert float(f["robot/mass"][()]) == float(row["robot.platform.mass"])
        for d in dofs:
            i = COORDINATES.index(d)
            assert float(row[f"me_{d}"]) == np.max(np.abs(e[:, i]))
            np.testing.assert_allclose(float(row[f"rmse_{d}"]), np.sqrt(np.mean(e[:, i] ** 2)),
                                       rtol=1e-12, atol=0)
    assert (out / "report" / "report.html").is_file()


def _viewer_figure(page: str) -> dict:
    import json
    import re

    m = re.search(r'<script type="application/json" id="cdpr-viewer-data">(.*?)</script>',
                  page, re.S)
    assert m is not None
    return json.loads(m.group(1))


@pytest.mark.slow
def test_report_viewer_draws_a_planar_robot_in_its_plane(tmp_path: Path) -> None:
    out = tmp_path / "c"
    r = _cdpr("compare", str(SCENARIOS / "planar4.yaml"), "-a", "bvls,nullspace", "--set",
              "simulation.duration=2.0", "-o", str(out), "-q", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    page = out / "report.html"
    fig = _viewer_figure(page.read_text())
    # both scenes look down the plane's normal (z), y up the screen: the xy plane faces
    # the reader
    for scene in ("scene", "scene2"):
        cam = fig["layout"][scene]["camera"]
        assert cam["up"] == {"x": 0.0, "y": 1.0, "z": 0.0}
        eye = np.array([cam["eye"][a] for a in "xyz"])
        assert eye[0] == 0.0 and eye[1] == 0.0 and eye[2] > 0.0
    # the robot is in its plane: every drawn cable point has z = 0 (planar4's plane)
    cables = [t for t in fig["data"] if t.get("scene") == "scene" and t.get("mode") == "lines"
              and t.get("name") not in ("frame", "reference", "travelled")]
    zs = [z for t in cables for z in t["z"] if z is not None]
    assert zs and all(z == 0.0 for z in zs)
    try:
        from chromium import Browser, find_chromium
    except ImportError:  # tests/ imported as a package
        from tests.chromium import Browser, find_chromium
    chromium = find_chromium()
    if chromium is None:
        pytest.skip("no Chromium installed (apt-get install -y chromium): the page's "
                    "camera is checked in its JSON only")
    browser = Browser(chromium, tmp_path / "profile")
    try:
        browser.call("Page.navigate", url=page.resolve().as_uri())
        state = browser.wait_for("document.body && document.body.getAttribute('data-viewer')")
        assert state == "ready"
        # plotly applied the camera: the scene's full layout holds it
        cam = browser.evaluate("(function(){var d=document.getElementById('cdpr-viewer');"
                               "var c=d._fullLayout.scene.camera;return [c.eye, c.up];})()")
        assert cam[1] == pytest.approx({"x": 0.0, "y": 1.0, "z": 0.0})
        assert cam[0]["x"] == pytest.approx(0.0) and cam[0]["y"] == pytest.approx(0.0)
        rect = browser.evaluate(
            "(function(){var e=document.getElementById('cdpr-viewer');e.scrollIntoView();"
            "var r=e.getBoundingClientRect();return {x:r.left+window.scrollX,"
            "y:r.top+window.scrollY,width:r.width,height:r.height};})()")
        browser.evaluate("new Promise(function(r){setTimeout(r,500)})")
        (tmp_path / "viewer.png").write_bytes(browser.screenshot(rect))
        assert browser.errors() == []
    finally:
        browser.close()
