"""The sweep folder: manifest, incremental summary, resume.

``DIR/sweep.json``
    What the sweep is (spec, base scenario text, digest of every case's overrides,
    columns). ``--resume`` refuses a folder whose manifest differs from the sweep asked for.
``DIR/summary.csv``
    One row per finished case, appended and flushed as each finishes (a killed sweep
    keeps every finished row; a torn last line is dropped on resume), rewritten in index
    order when the sweep ends. Deterministic: the same sweep gives the same bytes,
    whatever the engine, the number of workers or interruptions.
``DIR/summary.h5``
    The same table as HDF5 (one dataset per column, NaN for missing numbers), rewritten
    atomically every few seconds and at the end (no pyarrow here, so no parquet).
``DIR/timing.csv``
    Per-case wall and loop times (machine-dependent, so kept out of the summary).
``DIR/cases/``
    Per-case results files (``store: decimated`` or ``full``).
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from cdpr_cli import __version__
from cdpr_cli.errors import CdprError
from cdpr_cli.study.cases import Case
from cdpr_cli.study.spec import SweepSpec
from cdpr_cli.study.worker import DOFS, metric_columns

MANIFEST = "sweep.json"
SUMMARY_CSV = "summary.csv"
SUMMARY_H5 = "summary.h5"
TIMING_CSV = "timing.csv"
OWNED = (MANIFEST, SUMMARY_CSV, SUMMARY_H5, TIMING_CSV, "cases", "report")
"""What a sweep writes in its folder (what ``--overwrite`` removes; nothing else is)."""

FORMAT = "cdpr-sweep"
FORMAT_VERSION = 1
SNAPSHOT_EVERY = 5.0
"""Seconds between rewrites of ``summary.h5`` during a sweep."""


class SweepFolderError(CdprError):
    """The output folder cannot take this sweep (not empty, another sweep, ...)."""


def columns(spec: SweepSpec, dofs: tuple[str, ...] = DOFS) -> list[str]:
    """Summary columns: case identity, swept values, status, metrics, file; the metrics
    per pose coordinate are those of ``dofs`` (a motion pattern's free coordinates)."""
    ident = ["index", "group", "draw", "rep", "seed"]  # a swept `seed` is the seed column
    return [*ident, *(k for k in spec.keys if k not in ident), "status", "message",
            *metric_columns(dofs), "file"]


def cell(value: Any) -> str:
    """CSV text of a value: floats keep every digit (repr), lists/dicts as JSON."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float | int):
        return repr(value)
    if isinstance(value, str):
        return value
    return json.dumps(value)


def case_row(case: Case, result: dict[str, Any], base_seed: int, cols: Sequence[str]
             ) -> dict[str, str]:
    """The summary row of a case, every cell as CSV text."""
    row: dict[str, Any] = {"index": case.index, "group": case.group, "draw": case.draw,
                           "rep": case.rep, "seed": case.seed if case.seed is not None
                           else dict(case.values).get("seed", base_seed)}
    row.update(dict(case.values))
    row.update({k: v for k, v in result.items() if k in cols and k != "index"})
    return {c: cell(row.get(c)) for c in cols}


def manifest(spec: SweepSpec, base_text: str, digest: str, cols: Sequence[str],
             n_cases: int) -> dict[str, Any]:
    """The ``sweep.json`` content."""
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION, "cdpr_version": __version__,
        "name": spec.name, "sweep_file": spec.file, "sweep_text": spec.text,
        "base": str(spec.base), "base_text": base_text, "cases_sha256": digest,
        "n_cases": n_cases, "store": spec.store, "stride": spec.stride,
        "grid": [g.key for g in spec.grid], "random": [r.key for r in spec.random],
        "columns": list(cols),
    }


MAX_MANIFEST_BYTES = 16 * 1024 * 1024
"""Largest ``sweep.json`` read (it holds the sweep and base texts: a few kB)."""


def load_manifest(path: Path) -> dict[str, Any]:
    """Read and check a ``sweep.json``: every field the commands use, with its type.

    Raises
    ------
    SweepFolderError
        Missing, unreadable, too large, not JSON, or a field missing or of the wrong type
        (a tampered or foreign file): one sentence naming the field.
    """
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_MANIFEST_BYTES + 1)
    except FileNotFoundError:
        raise SweepFolderError(f"{path.parent}: not a sweep folder (no {MANIFEST})") from None
    except OSError as exc:
        raise SweepFolderError(f"{path}: unreadable: {exc.strerror or exc}") from None
    if len(data) > MAX_MANIFEST_BYTES:
        raise SweepFolderError(f"{path}: too large for a sweep manifest")
    try:
        man = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as exc:
        raise SweepFolderError(f"{path}: unreadable: not JSON ({exc})") from None
    if not isinstance(man, dict) or man.get("format") != FORMAT:
        raise SweepFolderError(f"{path}: not a cdpr sweep manifest")

    def bad(key: str, want: str) -> SweepFolderError:
        return SweepFolderError(f"{path}: field {key!r} must be {want}; the file was changed "
                                "by hand or is damaged (start again with --overwrite)")

    for key in ("name", "base", "store", "base_text", "cases_sha256"):
        if not isinstance(man.get(key), str):
            raise bad(key, "a string")
    n = man.get("n_cases")
    if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= 10**9:
        raise bad("n_cases", "a whole number of cases")
    s = man.get("stride")
    if s is not None and (isinstance(s, bool) or not isinstance(s, int) or s < 1):
        raise bad("stride", "a whole number >= 1")
    for key in ("grid", "random", "columns"):
        items = man.get(key)
        if not isinstance(items, list) or not all(isinstance(v, str) for v in items):
            raise bad(key, "a list of strings")
    if not {"index", "status"} <= set(man["columns"]):
        raise bad("columns", "a list of the summary's columns (index, status, ...)")
    return man


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def prepare_folder(out_dir: Path, man: dict[str, Any], *, resume: bool, overwrite: bool
                   ) -> dict[int, dict[str, str]]:
    """Make ``out_dir`` ready; return the rows already done (resume), by index.

    Raises
    ------
    SweepFolderError
        A non-empty folder without ``--overwrite`` or ``--resume``, or ``--resume`` of a
        folder that holds another sweep.
    """
    if out_dir.exists() and not out_dir.is_dir():
        raise SweepFolderError(f"{out_dir}: exists and is not a folder")
    entries = sorted(p.name for p in out_dir.iterdir()) if out_dir.is_dir() else []
    if resume:
        path = out_dir / MANIFEST
        if not path.is_file():
            raise SweepFolderError(f"{out_dir}: nothing to resume (no {MANIFEST}); run without "
                                   "--resume to start the sweep")
        old = load_manifest(path)
        diffs = [k for k in ("base_text", "cases_sha256", "n_cases", "store", "stride",
                             "columns") if old.get(k) != man.get(k)]
        if diffs:
            what = ("the base scenario changed since the sweep started" if "base_text" in diffs
                    else "the sweep differs from the one in this folder (" + ", ".join(diffs)
                    + ")")
            raise SweepFolderError(f"{out_dir}: cannot resume: {what}; start again with "
                                   "--overwrite or use another folder")
        return read_rows(out_dir / SUMMARY_CSV, man["columns"], man["n_cases"])
    if entries and not overwrite:
        raise SweepFolderError(
            f"{out_dir}: the folder is not empty ({', '.join(entries[:5])}"
            f"{', ...' if len(entries) > 5 else ''}); use --resume to finish the sweep in it, "
            "--overwrite to start it again, or another -o folder")
    if entries and overwrite:
        # only a sweep's own folder is cleared: a folder of user files without a
        # manifest keeps them all (its `cases` or `report` may be the user's)
        path = out_dir / MANIFEST
        if not path.is_file():
            raise SweepFolderError(
                f"{out_dir}: --overwrite replaces a sweep's own files, but this folder holds "
                f"no sweep (no {MANIFEST}) and is not empty ({', '.join(entries[:5])}"
                f"{', ...' if len(entries) > 5 else ''}); give another -o folder")
        load_manifest(path)  # a damaged one is said so, nothing is removed
    if overwrite:
        for name in OWNED:
            p = out_dir / name
            if p.is_dir():
                shutil.rmtree(p)
            else:
                p.unlink(missing_ok=True)
    out_dir.mkdir(parents=True, exist_ok=True)
    _atomic_write(out_dir / MANIFEST, json.dumps(man, indent=1).encode())
    return {}


def read_rows(path: Path, cols: Sequence[str], n_cases: int) -> dict[int, dict[str, str]]:
    """Rows of a summary CSV by index; a torn or foreign line is dropped (to be re-run)."""
    if not path.is_file():
        return {}
    rows: dict[int, dict[str, str]] = {}
    with path.open(newline="") as fh:
        text = fh.read()
    if text and not text.endswith("\n"):  # the last line was cut by a kill
        text = text[: text.rfind("\n") + 1]
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header != list(cols):
        return {}
    for values in reader:
        if len(values) != len(cols):
            continue
        row = dict(zip(cols, values, strict=True))
        try:
            index = int(row["index"])
            int(row.get("group") or 0)  # the report groups by it
        except ValueError:
            continue
        if 0 <= index < n_cases and row["status"]:
            rows[index] = row
    return rows


class SummaryWriter:
    """Appends rows to ``summary.csv`` as cases finish; snapshots ``summary.h5``.

    Parameters
    ----------
    out_dir : Path
        The sweep folder (prepared by :func:`prepare_folder`).
    cols : sequence of str
        The columns.
    done : dict
        Rows already in the folder (resume).
    """

    def __init__(self, out_dir: Path, cols: Sequence[str], done: dict[int, dict[str, str]]
                 ) -> None:
        self.out_dir = out_dir
        self.cols = list(cols)
        self.rows = dict(done)
        self._last_snapshot = time.monotonic()
        path = out_dir / SUMMARY_CSV
        # rewrite what survived (drops a torn last line), then append
        _atomic_write(path, self._csv_bytes(self.rows.values()))
        self.fh = path.open("a", newline="")
        self.timing = (out_dir / TIMING_CSV).open("a", newline="")
        if self.timing.tell() == 0:
            self.timing.write("index,wall_s,loop_s\n")

    def _csv_bytes(self, rows: Iterable[dict[str, str]]) -> bytes:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.cols)
        for r in sorted(rows, key=lambda r: int(r["index"])):
            w.writerow([r[c] for c in self.cols])
        return buf.getvalue().encode()

    def add(self, row: dict[str, str], wall_s: float = 0.0, loop_s: float = 0.0) -> None:
        """Record one finished case (one write and flush: a kill tears at most this line)."""
        self.rows[int(row["index"])] = row
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow([row[c] for c in self.cols])
        self.fh.write(buf.getvalue())
        self.fh.flush()
        self.timing.write(f"{row['index']},{wall_s:.6f},{loop_s:.6f}\n")
        self.timing.flush()
        if time.monotonic() - self._last_snapshot > SNAPSHOT_EVERY:
            self.snapshot()

    def snapshot(self) -> None:
        """Rewrite ``summary.h5`` from the rows so far (atomically)."""
        write_h5(self.out_dir / SUMMARY_H5, self.cols, list(self.rows.values()))
        self._last_snapshot = time.monotonic()

    def close(self) -> None:
        """Rewrite ``summary.csv`` in index order and ``summary.h5``; close the files."""
        self.fh.close()
        self.timing.close()
        _atomic_write(self.out_dir / SUMMARY_CSV, self._csv_bytes(self.rows.values()))
        self.snapshot()


def _numeric(values: Sequence[str]) -> Any:
    """int64 when every cell is an integer that fits (seeds keep every bit), else float64
    with NaN for empty cells, else None (a text column)."""
    import numpy as np

    if values and all(v.lstrip("-").isdigit() for v in values):
        ints = [int(v) for v in values]
        if all(-(2**63) <= i < 2**63 for i in ints):
            return np.array(ints, dtype=np.int64)
    try:
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=float)
    except ValueError:
        return None


def write_h5(path: Path, cols: Sequence[str], rows: Sequence[dict[str, str]]) -> None:
    """The summary as HDF5: one dataset per column (float64 where every cell is a number
    or empty, else UTF-8 strings), root attributes ``format`` and ``columns``."""
    import h5py

    rows = sorted(rows, key=lambda r: int(r["index"]))
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = "cdpr-sweep-summary"
            f.attrs["columns"] = json.dumps(list(cols))
            for c in cols:
                values = [r[c] for r in rows]
                arr = _numeric(values) if c not in ("status", "message", "file") else None
                if arr is not None:
                    f.create_dataset(c, data=arr)
                else:
                    f.create_dataset(c, data=values, dtype=h5py.string_dtype())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def read_summary(out_dir: Path) -> tuple[dict[str, Any], list[dict[str, str]]]:
    """The manifest and rows of a sweep folder (for reports)."""
    man = load_manifest(out_dir / MANIFEST)
    rows = read_rows(out_dir / SUMMARY_CSV, man["columns"], int(man["n_cases"]))
    return man, [rows[i] for i in sorted(rows)]
