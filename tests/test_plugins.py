"""Users' own methods in the compiled loop: the example plugin package installed into a
temporary environment and run through the command line, and broken plugins refused.

Oracles: the example allocator is the paper's null-space method written independently
(a Cholesky solve of the Gram matrix), so its tensions must equal the built-in
``nullspace``'s; the example controller is feed-forward plus PD, which is the built-in
``ctc`` with ``Kp = 100``, ``Kd = 20``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "plugins"
SHORT = ("--set", "simulation.duration=0.5")


def _install(package: Path, site: Path) -> None:
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                    "--no-build-isolation", "--target", str(site), str(package)],
                   check=True, capture_output=True, text=True)


def _cdpr(site: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    where = tmp_path_factory.mktemp("site")
    _install(EXAMPLE, where)
    return where


@pytest.mark.slow
def test_example_plugins_run_in_the_loop_like_their_built_in_twins(site: Path,
                                                                    tmp_path: Path) -> None:
    r = _cdpr(site, "env", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "example_nullspace" in r.stdout and "example_pd" in r.stdout
    assert "cdpr-example-plugins 0.1.0" in r.stdout
    runs = {"plugin": ["-a", "example_nullspace"], "builtin": ["-a", "nullspace"],
            "pd": ["--set", "controller={type: example_pd, params: [100, 20]}"],
            "ctc": ["--set", "controller={type: ctc, Kp: [100, 100, 100, 100, 100, 100], "
                    "Kd: [20, 20, 20, 20, 20, 20]}"]}
    for name, extra in runs.items():
        r = _cdpr(site, "run", "case1", *SHORT, *extra, "-o", f"{name}.h5", "-q", cwd=tmp_path)
        assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "plugin.h5") as f, h5py.File(tmp_path / "builtin.h5") as g:
        assert f.attrs["allocator"] == "example_nullspace"
        np.testing.assert_allclose(f["tension/requested"][()], g["tension/requested"][()],
                                   rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(f["state/pose"][()], g["state/pose"][()], rtol=0, atol=1e-9)
    with h5py.File(tmp_path / "pd.h5") as f, h5py.File(tmp_path / "ctc.h5") as g:
        assert f.attrs["controller"] == "example_pd"
        np.testing.assert_allclose(f["control/wrench"][()], g["control/wrench"][()],
                                   rtol=1e-12, atol=1e-9)
    r = _cdpr(site, "compare", str(ROOT / "scenarios" / "case1.yaml"), "--allocators",
              "bvls,example_nullspace", *SHORT,
              "-o", "rep", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "/example_nullspace" in r.stdout


def test_the_batch_api_takes_a_plugin(site: Path, tmp_path: Path) -> None:
    code = textwrap.dedent("""
        import numpy as np
        from cdpr_cli.allocation.batch import allocate_batch
        rng = np.random.default_rng(3)
        W = rng.standard_normal((20, 6, 8))
        U = rng.standard_normal((20, 6)) * 10
        a = allocate_batch("example_nullspace", W, U, 0.0, 100.0)
        b = allocate_batch("nullspace", W, U, 0.0, 100.0)
        assert np.allclose(a.tension, b.tension, rtol=1e-9, atol=1e-9)
        assert ((a.status & 4) != 0).tolist() == ((b.status & 4) != 0).tolist()
        print("ok")
    """)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


BROKEN = {
    "not_compiled": "def f(W, U, lo, hi, ref, out):\n    return 0\n",
    "wrong_signature": "import numba\n@numba.njit\ndef f(W, U):\n    return 0\n",
    "raises": ("import numba\n@numba.njit\ndef f(W, U, lo, hi, ref, out):\n"
               "    raise ValueError('boom')\n"),
    "missing": "x = 1\n",
}


@pytest.mark.parametrize("kind", sorted(BROKEN))
def test_a_broken_plugin_is_a_clear_error(kind: str, tmp_path: Path) -> None:
    pkg = tmp_path / "pkg"
    (pkg / "broken_plugin").mkdir(parents=True)
    (pkg / "broken_plugin" / "__init__.py").write_text(BROKEN[kind])
    (pkg / "pyproject.toml").write_text(textwrap.dedent(f"""
        [build-system]
        requires = ["hatchling>=1.21"]
        build-backend = "hatchling.build"
        [project]
        name = "broken-plugin"
        version = "0.0.1"
        [project.entry-points."cdpr.allocators"]
        broken_{kind} = "broken_plugin:f"
        [tool.hatch.build.targets.wheel]
        packages = ["broken_plugin"]
    """))
    site = tmp_path / "site"
    _install(pkg, site)
    r = _cdpr(site, "run", "case1", *SHORT, "-a", f"broken_{kind}", "-o", "r.h5", "-q",
              cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert f"plugin 'broken_{kind}' (package broken-plugin 0.0.1)" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "r.h5").exists()
