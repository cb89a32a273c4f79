"""``cdpr import caspr`` through the real command line."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "scenarios" / "robots" / "caspr"  # CASPR's model files, shipped (BSD-3)
ISSUE = re.compile(r"^error: (?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<path>\S+): .+$")


def cdpr(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "cdpr_cli", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)


def test_import_writes_a_valid_scenario(tmp_path: Path) -> None:
    d = REF / "CAROCA"
    out = tmp_path / "caroca.yaml"
    res = cdpr("import", "caspr", d / "CAROCA_bodies.xml", d / "CAROCA_cables.xml",
               "--trajectories", d / "CAROCA_trajectories.xml", "--trajectory", "traj_1",
               "-o", out)
    assert res.returncode == 0, res.stderr
    assert res.stdout == ""
    assert "Traceback" not in res.stderr
    val = cdpr("validate", out)
    assert val.returncode == 0, val.stderr
    assert "ok (CAROCA, 8 cables, 20 s)" in val.stdout
    again = cdpr("import", "caspr", d / "CAROCA_bodies.xml", d / "CAROCA_cables.xml", "-o", out)
    assert again.returncode == 2 and "--force" in again.stderr
    to_stdout = cdpr("import", "caspr", d / "CAROCA_bodies.xml", d / "CAROCA_cables.xml")
    assert to_stdout.returncode == 0 and to_stdout.stdout.startswith("schema_version: 1\n")


def test_refusal_exit_2_with_file_and_line() -> None:
    d = REF / "CAROCA"
    cables = d / "CAROCA_cables.xml"
    res = cdpr("import", "caspr", d / "CAROCA_bodies.xml", cables, "--cable-set", "nope")
    assert res.returncode == 2
    assert res.stdout == "" and "Traceback" not in res.stderr
    first = res.stderr.splitlines()[0]
    m = ISSUE.match(first)
    assert m, res.stderr
    assert m["file"] == str(cables)
    assert "<cables" in cables.read_text().splitlines()[int(m["line"]) - 1]
    assert "unknown cable set 'nope'; available: original, with_rotating_pulleys" in first


def _model(tmp_path: Path, name: str = "IPAnema_1") -> tuple[Path, Path]:
    """Copies of a shipped model's bodies and cables files in tmp_path."""
    out = []
    for kind in ("bodies", "cables"):
        dst = tmp_path / f"{name}_{kind}.xml"
        dst.write_bytes((REF / name / f"{name}_{kind}.xml").read_bytes())
        out.append(dst)
    return out[0], out[1]


def _refused_cleanly(res: subprocess.CompletedProcess[str], words: str) -> None:
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert words in res.stderr, res.stderr
    assert "Traceback" not in res.stderr and "internal error" not in res.stderr


def test_output_rules_as_every_command(tmp_path: Path) -> None:
    import os

    bodies, cables = _model(tmp_path)
    before = bodies.read_bytes()
    # its own input, even with --force: refused, the input intact
    _refused_cleanly(cdpr("import", "caspr", bodies, cables, "-o", bodies, "--force"),
                     "is the input")
    assert bodies.read_bytes() == before
    # a symbolic link (to an input, or anywhere): refused, the target intact
    link = tmp_path / "link.yaml"
    link.symlink_to(cables)
    _refused_cleanly(cdpr("import", "caspr", bodies, cables, "-o", link, "--force"),
                     "symbolic link")
    # a FIFO: refused at once, nothing blocks (the timeout would fail the test)
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    _refused_cleanly(cdpr("import", "caspr", bodies, cables, "-o", fifo, "--force"), "FIFO")
    # a folder
    _refused_cleanly(cdpr("import", "caspr", bodies, cables, "-o", tmp_path, "--force"),
                     "directory")
    # a good write leaves no temporary file beside it
    out = tmp_path / "out.yaml"
    assert cdpr("import", "caspr", bodies, cables, "-o", out).returncode == 0
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []


def test_a_failed_import_leaves_the_old_output_whole(tmp_path: Path) -> None:
    bodies, cables = _model(tmp_path)
    out = tmp_path / "out.yaml"
    out.write_text("kept\n")
    cables.write_text(cables.read_text().replace("</cables>", "", 1))  # not well-formed
    res = cdpr("import", "caspr", bodies, cables, "-o", out, "--force")
    _refused_cleanly(res, "not well-formed")
    assert out.read_text() == "kept\n"


@pytest.mark.parametrize("edit, words", [
    (lambda t: t.replace('encoding="utf-8"', 'encoding="x-nonsense"', 1), "cannot be decoded"),
    (lambda t: t.replace("<com_location>0.0 0.0 0.0</com_location>",
                         "<com_location>0 0 1e200</com_location>"), "out of range"),
])
def test_hostile_model_values_are_located_errors(tmp_path: Path, edit, words: str) -> None:
    bodies, cables = _model(tmp_path)
    text = bodies.read_text()
    changed = edit(text)
    assert changed != text
    bodies.write_text(changed)
    res = cdpr("import", "caspr", bodies, cables)
    _refused_cleanly(res, words)
    assert ISSUE.match(res.stderr.splitlines()[0]) or res.stderr.startswith(f"error: {bodies}:")


def test_an_endless_input_is_read_with_a_bound(tmp_path: Path) -> None:
    _, cables = _model(tmp_path)
    _refused_cleanly(cdpr("import", "caspr", "/dev/zero", cables), "too large")


def test_names_from_the_input_cannot_inject_yaml(tmp_path: Path) -> None:
    """A link name and a file name holding a newline, U+2028 and a YAML line: the scenario
    gets no disturbance, and the text appears only escaped."""
    import yaml

    payload = "disturbances: [{type: constant, wrench: [0, 0, -5000, 0, 0, 0]}]"
    bodies, cables = _model(tmp_path)
    bodies.write_text(bodies.read_text().replace(
        'name="', f'name="x&#10;{payload}&#10;#\u2028{payload}\u2028# ', 1), encoding="utf-8")
    evil = tmp_path / f"c\n{payload}\n#\u2028_cables.xml"
    cables.rename(evil)
    out = tmp_path / "out.yaml"
    res = cdpr("import", "caspr", bodies, evil, "-o", out)
    assert res.returncode == 0, res.stderr
    text = out.read_text(encoding="utf-8")
    doc = yaml.safe_load(text)
    assert "disturbances" not in doc
    assert all(ord(ch) < 128 for ch in text)  # escaped, not raw
    assert not any(line.startswith("disturbances") for line in text.splitlines())
    val = cdpr("validate", out)
    assert val.returncode == 0, val.stderr
