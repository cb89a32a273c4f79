"""The wheel works on its own: built, installed (not editable) in a fresh venv, and
running a bundled scenario from a folder that holds no scenario (issue 15).

The fresh venv gets its dependencies (numpy, numba, ...) by a ``.pth`` line pointing
at this interpreter's site-packages, so nothing is downloaded; that folder is only a
path entry there, so this environment's editable install of cdpr is not seen (the
test checks that ``cdpr_cli`` is imported from the venv). Everything is written under
``tmp_path``, the numba cache included, so the run compiles the kernels cold (about
30 s on a free core).
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.packaging


def test_wheel_installs_and_runs_a_bundled_scenario(tmp_path: Path) -> None:
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps",
                    "--no-build-isolation", "--no-cache-dir", "-q", "-w", str(dist)],
                   check=True, timeout=300, cwd=tmp_path)
    (wheel,) = dist.glob("cdpr-*.whl")

    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=False)
    python = env_dir / "bin" / "python"
    site = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig."
                                "get_paths()['purelib'])"], capture_output=True, text=True,
                               check=True).stdout.strip())
    deps = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (site / "_cdpr_test_deps.pth").write_text("\n".join(sorted(deps)) + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install",
                    "--no-deps", "--no-cache-dir", "-q", str(wheel)], check=True, timeout=300)

    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba-cache")
    work = tmp_path / "work"
    work.mkdir()

    def cdpr(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([str(env_dir / "bin" / "cdpr"), *args], capture_output=True,
                              text=True, cwd=work, env=env, timeout=900)

    where = subprocess.run([str(python), "-c", "import cdpr_cli; print(cdpr_cli.__file__)"],
                           capture_output=True, text=True, cwd=work, env=env, check=True)
    assert Path(where.stdout.strip()).is_relative_to(env_dir), where.stdout

    listed = cdpr("scenarios")
    assert listed.returncode == 0, listed.stderr
    names = dict(line.split("\t") for line in listed.stdout.splitlines())
    # every scenario of the source tree's scenarios/ folder is bundled
    assert set(names) == ({f.stem for f in (ROOT / "scenarios").glob("*.yaml")}
                          | {f"robots/{f.stem}"
                             for f in (ROOT / "scenarios" / "robots").glob("*.yaml")})
    assert all(Path(p).is_relative_to(env_dir) for p in names.values())

    assert cdpr("validate", "case1").returncode == 0
    run = cdpr("run", "case1", "-q", "--set", "simulation.duration=0.05", "-o", "r.h5")
    assert run.returncode == 0, run.stderr
    assert "complete: 51/51 samples" in run.stderr
    assert (work / "r.h5").stat().st_size > 0
    assert cdpr("--version").stdout.strip().startswith("cdpr ")

    # the Python API finds the bundled scenarios too, and runs from the wheel
    api = subprocess.run([str(python), "-c", "import cdpr_cli as cdpr\n"
                          "s = cdpr.load('case1').with_(**{'simulation.duration': 0.05})\n"
                          "print(s.name, cdpr.simulate(s).n_samples)"],
                         capture_output=True, text=True, cwd=work, env=env, timeout=900)
    assert api.stdout.split() == ["case1-nominal", "51"], api.stderr
