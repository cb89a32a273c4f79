"""``docs/design.md``'s walk-through, followed to the letter: in a copy of the package, add
an allocator module and one registry line, then run it through the command line."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "docs" / "design.md"


def _blocks() -> list[str]:
    """The Python code blocks of the 'Adding an allocator' section."""
    text = DESIGN.read_text()
    section = text[text.index("## Adding an allocator"):text.index("## Adding a controller")]
    return [re.sub(r"^   ", "", b, flags=re.M) for b in
            re.findall(r"```python\n(.*?)```", section, flags=re.S)]


@pytest.mark.slow
def test_adding_an_allocator_is_one_module_and_one_registry_line(tmp_path: Path) -> None:
    module, entry = _blocks()
    pkg = tmp_path / "cdpr_cli"
    shutil.copytree(ROOT / "cdpr_cli", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    (pkg / "allocation" / "my_method.py").write_text(module)
    registry = pkg / "allocation" / "registry.py"
    text = registry.read_text()
    anchor = 'ALLOCATORS: Registry[AllocatorSpec] = Registry("allocator", [\n'
    assert anchor in text
    registry.write_text(text.replace(anchor, anchor + "    " + entry.strip() + "\n"))
    env = {**os.environ, "PYTHONPATH": str(tmp_path),
           "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    r = subprocess.run([sys.executable, "-m", "cdpr_cli", "run",
                        str(ROOT / "scenarios" / "case1.yaml"), "-a", "my_method", "--set",
                        "simulation.duration=0.2", "-o", "r.h5", "-q"], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=1200)
    assert "complete: 201/201 samples with my_method" in r.stderr, r.stderr
    with h5py.File(tmp_path / "r.h5") as f:
        assert f.attrs["allocator"] == "my_method"
        lo = f["robot/tension_min"][()]
        # the method clips its reference (0 N, PinvOptions has none) to the bounds: lo
        np.testing.assert_array_equal(f["tension/requested"][()],
                                      np.broadcast_to(lo, f["tension/requested"].shape))
