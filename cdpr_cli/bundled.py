"""The example scenarios and robot presets that ship with cdpr.

An installed wheel carries them as package data in ``cdpr_cli/scenarios/`` (hatch
``force-include`` of the repository's ``scenarios/``); a source checkout or editable
install reads the repository's folder. The examples (``scenarios/*.yaml``) are named
by their stem (``case1``), the robot presets (``scenarios/robots/*.yaml``) by
``robots/<stem>`` (``robots/ipanema1``), or by the stem alone where no example has it
(``ipanema1``). ``cdpr run case1`` (or ``case1.yaml``) loads the bundled file when no
such file exists in the current folder; ``cdpr scenarios`` lists them and prints one.
The CASPR model files the presets were imported from are in
``scenarios/robots/caspr/`` (BSD-3, licence beside them).
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def scenarios_dir() -> Path | None:
    """Folder of the bundled scenarios: inside the package when installed from a wheel,
    else the source checkout's ``scenarios/``; None if neither exists."""
    for folder in (_PACKAGE / "scenarios", _PACKAGE.parent / "scenarios"):
        if folder.is_dir():
            return folder
    return None


def bundled_scenarios() -> dict[str, Path]:
    """``{name: path}`` of the bundled scenarios: ``case1`` for ``scenarios/case1.yaml``,
    ``robots/ipanema1`` for ``scenarios/robots/ipanema1.yaml``."""
    folder = scenarios_dir()
    if folder is None:
        return {}
    found = {p.stem: p for p in sorted(folder.glob("*.yaml"))}
    found.update({f"robots/{p.stem}": p for p in sorted((folder / "robots").glob("*.yaml"))})
    return found


def find_bundled(name: str) -> Path | None:
    """The bundled scenario ``name``, or None.

    ``name`` is a key of :func:`bundled_scenarios` (``case1``, ``robots/ipanema1``),
    optionally with ``.yaml``, or a robot preset's stem alone (``ipanema1``) when no
    example has that stem.
    """
    if not name or "\\" in name:
        return None
    stem = name[:-5] if name.endswith(".yaml") else name
    known = bundled_scenarios()
    return known.get(stem) or known.get(f"robots/{stem}")


def bundled_names_hint(name: str) -> str:
    """``"; bundled scenarios: case1, ..."`` when ``name`` looks like a bundled name
    (no folder, or ``robots/``), else ``""``: for a "no such file" message."""
    folder = name.replace("\\", "/").rpartition("/")[0]
    if folder not in ("", "robots"):
        return ""
    names = list(bundled_scenarios())
    return f"; bundled scenarios: {', '.join(names)}" if names else ""
