"""Read a scenario file into a validated :class:`~cdpr_cli.scenario.models.Scenario`.

Every problem is reported at once as :class:`~cdpr_cli.errors.Issue` items of a
:class:`~cdpr_cli.errors.ScenarioError`, each with the line and column of the
offending YAML node. To get there the YAML is composed into nodes and built into
plain Python data by hand, recording the position of every mapping key and value
and every sequence item under its path; pydantic's error locations are then
walked through the data to find the node.

PyYAML quirks handled here: duplicate keys (PyYAML keeps the last one silently)
are rejected, and ``1e-3`` (no dot, a string to YAML 1.1) reads as a float.

No numpy here: ``cdpr validate`` must stay fast.
"""

from __future__ import annotations

import difflib
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import yaml
from pydantic import TypeAdapter, ValidationError
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from cdpr_cli.errors import Issue, ScenarioError
from cdpr_cli.scenario import models
from cdpr_cli.scenario.models import (
    SEMANTIC_ERROR,
    AllocatorConfig,
    Initial,
    Robot,
    Scenario,
    Segment,
    cross_problems,
)

__all__ = ["MAX_DEPTH", "MAX_INPUT_BYTES", "MAX_NODES", "SET_FILE", "LoadedScenario",
           "ScenarioLoader", "YamlLimitError", "decode_yaml_bytes", "load_scenario",
           "load_scenario_text", "parse_yaml"]

SET_FILE = "--set"
"""``Issue.file`` of problems that come from a ``--set`` override."""

Path = tuple[Any, ...]
"""A path into the data: mapping keys and list indices."""
Position = tuple[int, int]
"""1-based (line, col) of a node; (0, 0) when unknown."""


MAX_INPUT_BYTES = 1 << 18
"""Largest scenario file or text (256 KiB). The shipped scenarios are 1-3 kB; 256 KiB holds
some 4,000 cables. Reading stops there, so ``validate /dev/zero`` ends at once."""

MAX_DEPTH = 64
"""Deepest nesting of mappings and lists. A scenario nests 5 levels; PyYAML composes
recursively and hit Python's recursion limit near 1,000 levels (a traceback)."""

MAX_NODES = 50_000
"""Most YAML nodes, counting each expansion of an alias (``*anchor``): a 2.9 kB "billion
laughs" file expands into ~10^9 nodes (300 GB). 50,000 nodes is 5x a scenario with 1,000
cables; PyYAML's pure-Python scanner takes ~0.1 ms per node, so the limit also bounds the
time to about 5 s."""


class YamlLimitError(yaml.MarkedYAMLError):
    """Well-formed YAML that exceeds :data:`MAX_DEPTH` or :data:`MAX_NODES`."""


class ScenarioLoader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e-3`` and ``1.0e5`` as floats, with bounded nesting.

    YAML 1.1's float pattern needs a dot and a signed exponent; scientific
    notation without them would silently become a string. Composing a node deeper
    than :data:`MAX_DEPTH` raises :class:`YamlLimitError` at that node.
    """

    _depth = 0
    _composed = 0

    def compose_node(self, parent: Node | None, index: Any) -> Node | None:
        self._depth += 1
        self._composed += 1
        try:
            if self._depth > MAX_DEPTH or self._composed > MAX_NODES:
                what = (f"nested deeper than {MAX_DEPTH} levels" if self._depth > MAX_DEPTH
                        else f"more than {MAX_NODES:,} nodes")
                raise YamlLimitError(problem=f"the document is {what}; a scenario needs far "
                                     "less", problem_mark=self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


MAX_INT_DIGITS = 308
"""Most digits of a YAML integer: a longer one exceeds any float (1.8e308) and, past
4,300 digits, Python's own limit on converting text to int (a ValueError)."""


def _construct_int(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> Any:
    """YAML 1.1 integers, refusing more than :data:`MAX_INT_DIGITS` digits at the node."""
    digits = sum(ch.isdigit() for ch in str(node.value))
    if digits > MAX_INT_DIGITS:
        raise yaml.constructor.ConstructorError(
            None, None, f"an integer of {digits:,} digits is too large (at most "
            f"{MAX_INT_DIGITS}; floats go up to 1.8e308)", node.start_mark)
    return yaml.SafeLoader.construct_yaml_int(loader, node)


ScenarioLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)

ScenarioLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


@dataclass
class _Positions:
    """Where each node of the built data came from."""

    values: dict[Path, Position] = field(default_factory=dict)
    keys: dict[Path, Position] = field(default_factory=dict)


def _pos(node: Node) -> Position:
    return node.start_mark.line + 1, node.start_mark.column + 1


_MERGE = "tag:yaml.org,2002:merge"


class _Builder:
    """Build plain data from a YAML node tree, recording positions and duplicate keys."""

    def __init__(self, loader: ScenarioLoader, file: str) -> None:
        self.loader = loader
        self.file = file
        self.positions = _Positions()
        self.issues: list[Issue] = []
        self._active: set[int] = set()  # nodes being built, to catch recursive aliases
        self._built = 0  # nodes built, alias expansions included

    def build(self, node: Node, path: Path) -> Any:
        self._built += 1
        if self._built > MAX_NODES:
            raise YamlLimitError(problem=f"aliases expand to more than {MAX_NODES:,} nodes; "
                                 "repeat fewer anchors (or write the values out)",
                                 problem_mark=node.start_mark)
        self.positions.values.setdefault(path, _pos(node))
        if isinstance(node, ScalarNode):
            value = self.loader.construct_object(node, deep=True)
            if isinstance(value, str) and _SURROGATE.search(value):
                self._issue(node, path, _SURROGATE_MESSAGE)
                return _SURROGATE.sub("\ufffd", value)  # validation goes on with the rest
            return value
        if id(node) in self._active:
            self._issue(node, path, "recursive alias")
            return None
        self._active.add(id(node))
        try:
            if isinstance(node, SequenceNode):
                return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
            if isinstance(node, MappingNode):
                return self._mapping(node, path)
            return self.loader.construct_object(node, deep=True)
        finally:
            self._active.discard(id(node))

    def _mapping(self, node: MappingNode, path: Path) -> dict[Any, Any]:
        first: dict[Any, Position] = {}
        for knode, _ in node.value:
            if knode.tag == _MERGE or not isinstance(knode, ScalarNode):
                continue
            key = self.loader.construct_object(knode)
            if key in first:
                line, col = first[key]
                self._issue(knode, (*path, key), f"duplicate key {key!r} (first given at line "
                                                 f"{line}, col {col}); give each key once")
            else:
                first[key] = _pos(knode)
        # Merge keys (<<: *anchor) come first and explicit keys override them, as in YAML.
        self.loader.flatten_mapping(node)
        out: dict[Any, Any] = {}
        for knode, vnode in node.value:
            if not isinstance(knode, ScalarNode):
                self._issue(knode, path, "mapping keys must be plain names")
                continue
            key = self.loader.construct_object(knode)
            if isinstance(key, str) and _SURROGATE.search(key):
                self._issue(knode, path, f"mapping key {_SURROGATE_MESSAGE}")
                continue
            try:
                hash(key)
            except TypeError:
                self._issue(knode, path, "mapping keys must be plain names")
                continue
            if not isinstance(key, str):  # `~:`, `3:`, `on:` (YAML 1.1 reads it as true)
                shown = {None: "null", True: "true", False: "false"}.get(key, repr(key)) \
                    if isinstance(key, bool | None) else repr(key)
                self._issue(knode, path, f"a key must be a string, got {shown} "
                                         f"({knode.value!r} in the file; quote it)")
                continue
            self.positions.keys[(*path, key)] = _pos(knode)
            self.positions.values.pop((*path, key), None)  # the last duplicate wins
            out[key] = self.build(vnode, (*path, key))
        return out

    def _issue(self, node: Node, path: Path, message: str) -> None:
        line, col = _pos(node)
        self.issues.append(Issue(self.file, line, col, _dotted(path), message))


_SURROGATE = re.compile("[\ud800-\udfff]")
_SURROGATE_MESSAGE = ("contains a lone surrogate (an escape such as \\ud800 that is not a "
                      "character); remove it")


def _line_col(text: str, index: int) -> Position:
    """1-based (line, col) of character ``index`` of ``text``."""
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


def _yaml_issue(file: str, exc: yaml.YAMLError, text: str = "") -> Issue:
    """A YAML syntax error as an Issue at its position."""
    if isinstance(exc, YamlLimitError):
        mark = exc.problem_mark
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (0, 0)
        return Issue(file, line, col, "", f"too large: {exc.problem}")
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        text = " ".join(p for p in (exc.context, exc.problem) if p) or str(exc)
        if exc.context_mark is not None and exc.problem_mark is not None and exc.context:
            text = f"{exc.problem} ({exc.context} at line {exc.context_mark.line + 1})"
        line, col = (mark.line + 1, mark.column + 1) if mark is not None else (0, 0)
        # A constructor error (e.g. an unknown !!tag) is well-formed YAML we refuse to build.
        kind = "YAML error" if isinstance(exc, yaml.constructor.ConstructorError) else (
            "YAML syntax error")
        return Issue(file, line, col, "", f"{kind}: {text}")
    if isinstance(exc, yaml.reader.ReaderError):
        line, col = _line_col(text, exc.position) if text else (0, 0)
        char = exc.character
        point = ord(char) if isinstance(char, str) else int(char)
        code = f"U+{point:04X}"
        if point == 0:
            return Issue(file, line, col, "", "contains a NUL character: UTF-16 or UTF-32 text "
                                              "without a byte-order mark? Save it as UTF-8")
        return Issue(file, line, col, "", f"contains the control character {code}, which YAML "
                                          "does not allow; remove it (or write it as an escape "
                                          "in a double-quoted string)")
    return Issue(file, 0, 0, "", f"YAML error: {exc}")


def parse_yaml(text: str, file: str = "<string>") -> tuple[Any, _Positions, list[Issue]]:
    """Parse YAML text into plain data, node positions and issues (syntax, duplicates).

    Parameters
    ----------
    text : str
        The YAML document.
    file : str
        Name used in the issues.

    Returns
    -------
    data : Any
        The document as dicts, lists and scalars; ``None`` if empty or unparsable.
    positions : _Positions
        1-based (line, col) of each value and key, by path.
    issues : list of Issue
        Problems found; data is ``None`` after a syntax error.
    """
    if len(text) > MAX_INPUT_BYTES:
        return None, _Positions(), [Issue(file, 0, 0, "", f"too large: {len(text):,} characters, "
                                                          f"more than the limit of "
                                                          f"{MAX_INPUT_BYTES:,}")]
    try:
        loader = ScenarioLoader(text)  # checks the characters of the whole text
    except yaml.YAMLError as exc:
        return None, _Positions(), [_yaml_issue(file, exc, text)]
    builder = _Builder(loader, file)
    try:
        root = loader.get_single_node()
        data = None if root is None else builder.build(root, ())
        builder.positions.values.setdefault((), (1, 1))  # an empty file
    except yaml.YAMLError as exc:
        return None, builder.positions, [*builder.issues, _yaml_issue(file, exc, text)]
    finally:
        loader.dispose()
    return data, builder.positions, builder.issues


# --- overrides ---------------------------------------------------------------------------------


def _apply_overrides(
    data: Any, overrides: Sequence[str]
) -> tuple[Any, list[tuple[Path, str]], list[Issue]]:
    """Apply ``a.b.c=VALUE`` overrides (VALUE is YAML) to the data, before validation.

    Missing mappings along the path are created; list items are addressed by index.
    Returns the new data, the (path, override) pairs applied and the issues of
    malformed overrides.
    """
    if data is None:
        data = {}
    paths: list[tuple[Path, str]] = []
    issues: list[Issue] = []
    for text in overrides:
        key, sep, raw = text.partition("=")
        key = key.strip()
        parts = key.split(".")
        if not sep or not key or any(not p for p in parts):
            issues.append(Issue(SET_FILE, 0, 0, _clip(key),
                                f"malformed override {_clip(text)!r}: expected "
                                "dotted.key=VALUE, e.g. simulation.dt=0.002"))
            continue
        value, _, bad = parse_yaml(raw, SET_FILE)
        if bad:
            problem = "; ".join(i.message for i in bad)
            issues.append(Issue(SET_FILE, 0, 0, _clip(key),
                                f"value of {_clip(text)!r} is not valid: {problem}"))
            continue
        error, path = _set_path(data, parts, value)
        if error:
            issues.append(Issue(SET_FILE, 0, 0, _clip(key),
                                f"cannot apply {_clip(text)!r}: {error}"))
        else:
            paths.append((path, text))
    return data, paths, issues


def _clip(text: str, n: int = 80) -> str:
    """``text``, cut to ``n`` characters for a message (a 5,000-digit value is not echoed)."""
    return text if len(text) <= n else text[: n - 3] + "..."


def _set_path(data: Any, parts: list[str], value: Any) -> tuple[str, Path]:
    """Set ``value`` at ``parts`` inside ``data`` in place; return (error or "", real path)."""
    if not isinstance(data, dict):
        return "the scenario is not a mapping", ()
    cur: Any = data
    path: list[Any] = []
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        where = ".".join(parts[:i]) or "the top level"
        if isinstance(cur, dict):
            if last:
                cur[part] = value
            else:
                if part not in cur or cur[part] is None:
                    cur[part] = {}  # e.g. --set noise.pose_std=... without a noise section
                cur = cur[part]
            path.append(part)
        elif isinstance(cur, list):
            if not re.fullmatch(r"-?[0-9]+", part):
                return f"{where} is a list: use an index, not {part!r}", ()
            if len(part) > 18:  # int() of thousands of digits is slow or refused
                return f"index {part[:20]}... out of range: {where} has {len(cur)} items", ()
            idx = int(part)
            if not -len(cur) <= idx < len(cur):
                return f"index {idx} out of range: {where} has {len(cur)} items", ()
            idx %= len(cur)
            if last:
                cur[idx] = value
            else:
                cur = cur[idx]
            path.append(idx)
        else:
            return f"{where} is a single value, not a mapping or a list", ()
    return "", tuple(path)


# --- pydantic errors to issues -----------------------------------------------------------------


def _dotted(path: Sequence[Any]) -> str:
    return ".".join(str(p) for p in path)


def _locate(data: Any, loc: Sequence[Any]) -> tuple[Path, Any, Any]:
    """Walk a pydantic ``loc`` through the data.

    Union member tags in ``loc`` (a discriminated union's ``type`` value, or the
    name of a member when the node is a list or scalar) are not in the data and
    are skipped. A name missing from a mapping is a missing key: the walk stops there.

    Returns
    -------
    path : tuple
        Real path of the deepest node reached.
    missing : Any
        The key missing from that mapping, or None.
    node : Any
        The data at ``path``.
    """
    cur = data
    path: list[Any] = []
    for el in loc:
        if isinstance(cur, dict):
            try:
                present = el in cur
            except TypeError:
                present = False
            if present:
                path.append(el)
                cur = cur[el]
            elif cur.get("type") == el:
                continue
            else:
                return tuple(path), el, cur
        elif isinstance(cur, list) and isinstance(el, int) and 0 <= el < len(cur):
            path.append(el)
            cur = cur[el]
    return tuple(path), None, cur


def _known_keys() -> list[str]:
    """Every field name of the scenario models, for "did you mean" hints."""
    names: set[str] = set()
    for obj in models.model_classes():
        names.update(obj.model_fields)
    from cdpr_cli.allocation.registry import ALLOCATORS

    for spec in ALLOCATORS.entries:
        names.update(spec.options.model_fields)
    return sorted(names)


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _message(etype: str, msg: str, ctx: dict[str, Any], value: Any, key: Any) -> str:
    """Reword pydantic's messages for people editing a YAML file."""
    if etype == "missing":
        return f"missing required key {key!r}"
    if etype == "extra_forbidden":
        hint = difflib.get_close_matches(str(key), _known_keys(), n=1, cutoff=0.75)
        return f"unknown key {key!r}" + (f"; did you mean {hint[0]!r}?" if hint else "")
    if etype == "union_tag_invalid":
        return (f"unknown type {ctx.get('tag')!r}; expected one of "
                f"{ctx.get('expected_tags')}")
    if etype == "union_tag_not_found":
        return f"missing key {ctx.get('discriminator', 'type')!r}".replace("''", "'")
    if etype == "literal_error":
        return f"must be {ctx.get('expected')}, got {_short(value)}"
    if etype == "finite_number":
        return f"must be a finite number, got {_short(value)}"
    if etype in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[etype]
        bound = next(iter(ctx.values()), "?")
        return f"must be {op} {bound}, got {_short(value)}"
    if etype in ("model_type", "dict_type", "model_attributes_type"):
        return f"must be a mapping of keys, got {_short(value)}"
    if etype == "list_type":
        return f"must be a list, got {_short(value)}"
    if etype == "string_type":
        return f"must be a string, got {_short(value)}"
    if etype in ("float_type", "float_parsing"):
        return f"must be a number, got {_short(value)}"
    if etype in ("int_type", "int_from_float", "int_parsing"):
        return f"must be an integer, got {_short(value)}"
    return msg


def _issues_from_errors(
    file: str, errors: list[Any], data: Any, positions: _Positions,
    overridden: list[tuple[Path, str]],
) -> list[Issue]:
    """Turn pydantic errors into positioned issues, one per path (union branches merged)."""
    flat: list[tuple[tuple[Any, ...], str, str, dict[str, Any], Any]] = []

    def flatten(errs: Sequence[Any], prefix: tuple[Any, ...]) -> None:
        for e in errs:
            ctx = e.get("ctx") or {}
            loc = (*prefix, *e["loc"])
            if e["type"] == SEMANTIC_ERROR:
                for sub, msg in ctx.get("problems", []):
                    flat.append(((*loc, *sub), "semantic", msg, {}, None))
                flatten(ctx.get("errors", []), loc)
            else:
                flat.append((loc, e["type"], e["msg"], ctx, e.get("input")))

    flatten(errors, ())

    merged: dict[tuple[str, str, Position], list[str]] = {}
    for loc, etype, msg, ctx, value in flat:
        path, missing, node = _locate(data, loc)
        if etype in ("union_tag_invalid", "union_tag_not_found") and isinstance(node, dict):
            if "type" in node:
                path, missing = (*path, "type"), None
            else:
                missing = "type"
        key = missing if missing is not None else (path[-1] if path else None)
        text = _message(etype, msg, ctx, value, key)
        full = (*path, missing) if missing is not None else path
        where: tuple[str, Position]
        # The last override covering this path is the one that set it.
        # ... or the one that created it (a typo in the key: `--set simulaton.dt=...`)
        origin = next((o for p, o in reversed(overridden)
                       if full[: len(p)] == p
                       or (p[: len(full)] == full and full not in positions.keys
                           and full not in positions.values)), None)
        if origin is not None:
            where = (SET_FILE, (0, 0))
            text += f" (from --set {_clip(origin)})"
        elif etype == "extra_forbidden" and path in positions.keys:
            where = (file, positions.keys[path])
        else:
            where = (file, positions.values.get(path, (0, 0)))
        slot = (where[0], _dotted(full), where[1])
        if text not in merged.setdefault(slot, []):
            merged[slot].append(text)
    return [Issue(f, line, col, path, "; or ".join(texts))
            for (f, path, (line, col)), texts in merged.items()]


_TRAJECTORY = TypeAdapter(list[Segment])


def _valid_or_none(validate: Any, value: Any) -> Any:
    try:
        return validate(value)
    except ValidationError:
        return None


def _partial_problems(data: Any) -> list[tuple[tuple[Any, ...], str]]:
    """Cross-section problems among the sections that are valid on their own."""
    if not isinstance(data, dict):
        return []
    return cross_problems(
        _valid_or_none(Robot.model_validate, data.get("robot")),
        _valid_or_none(Initial.model_validate, data.get("initial")),
        _valid_or_none(_TRAJECTORY.validate_python, data.get("trajectory")),
        _valid_or_none(AllocatorConfig.model_validate, data.get("allocator")),
    )


# --- public API --------------------------------------------------------------------------------


@dataclass(frozen=True)
class LoadedScenario:
    """A validated scenario and where it came from.

    Attributes
    ----------
    path : str
        The file as given (``"<string>"`` for text).
    text : str
        The YAML as given, before overrides.
    model : Scenario
        The validated scenario, overrides applied, defaults filled.
    overrides : tuple of str
        The ``--set`` overrides applied, as given.
    positions : dict
        ``(line, col)`` (1-based) of each node of the file, keyed by its path tuple,
        e.g. ``("initial", "pose", 3)``.
    """

    path: str
    text: str
    model: Scenario
    overrides: tuple[str, ...] = ()
    positions: dict[Path, Position] = field(default_factory=dict)

    def issue(self, path: Sequence[Any], message: str) -> Issue:
        """An :class:`Issue` at the node ``path`` of this file (its parent's position when
        the node itself is not in the file, e.g. a default)."""
        loc = tuple(path)
        while loc and loc not in self.positions:
            loc = loc[:-1]
        line, col = self.positions.get(loc, (0, 0))
        return Issue(self.path, line, col, _dotted(path), message)

    def resolved_json(self) -> str:
        """JSON of the validated scenario with every default filled in."""
        return self.model.model_dump_json()


def load_scenario_text(
    text: str, file: str = "<string>", overrides: Sequence[str] = ()
) -> LoadedScenario:
    """Validate scenario YAML text.

    Parameters
    ----------
    text : str
        The YAML document.
    file : str
        Name used in issues.
    overrides : sequence of str
        ``dotted.key=VALUE`` items (VALUE parsed as YAML) applied before validation;
        list items are addressed by index, e.g. ``robot.cables.0.base=[0,2,0]``.

    Returns
    -------
    LoadedScenario

    Raises
    ------
    ScenarioError
        With every problem found, each at its line and column.
    """
    overrides = tuple(overrides)
    data, positions, issues = parse_yaml(text, file)
    if data is None and issues:  # a syntax error: nothing to validate
        raise ScenarioError(issues)
    if data is None and not overrides:
        raise ScenarioError([Issue(file, 1, 1, "", "the file is empty; a scenario is a mapping "
                                                   "that starts with `schema_version: 1`")])
    data, overridden, set_issues = _apply_overrides(data, overrides)
    issues += set_issues
    try:
        model = Scenario.model_validate(data)
    except ValidationError as exc:
        errors: list[dict[str, Any]] = [dict(e) for e in exc.errors(include_url=False)]
        # Cross-section checks run only when everything else is valid; run them on the
        # valid sections too, so that a file's problems all come out at once.
        if not any(e["type"] == SEMANTIC_ERROR and not e["loc"] for e in errors):
            extra = _partial_problems(data)
            if extra:
                errors.append({"type": SEMANTIC_ERROR, "loc": (), "msg": "",
                               "ctx": {"problems": extra}})
        issues += _issues_from_errors(file, errors, data, positions, overridden)
        raise ScenarioError(issues) from None
    if issues:
        raise ScenarioError(issues)
    return LoadedScenario(path=file, text=text, model=model, overrides=overrides,
                          positions=positions.values)


def read_yaml_file(path: str | os.PathLike[str]) -> tuple[str, str]:
    """The text of a YAML file, read with a bound and decoded (:func:`decode_yaml_bytes`).

    A path that does not exist may name a bundled scenario (``case1``). Returns
    ``(file, text)``, ``file`` the path actually read.

    Raises
    ------
    ScenarioError
        A file that cannot be read, is too large or is not text: one issue at 0:0.
    """
    file = os.fspath(path)
    if not os.path.exists(file):
        from cdpr_cli.bundled import find_bundled

        bundled = find_bundled(file)  # `cdpr run case1`: the scenario shipped with cdpr
        file = os.fspath(bundled) if bundled is not None else file
    try:
        with open(file, "rb") as fh:
            data = fh.read(MAX_INPUT_BYTES + 1)  # bounded: /dev/zero or a FIFO ends here
    except FileNotFoundError:
        from cdpr_cli.bundled import bundled_names_hint

        raise ScenarioError([Issue(file, 0, 0, "", "no such file"
                                   + bundled_names_hint(file))]) from None
    except IsADirectoryError:
        raise ScenarioError([Issue(file, 0, 0, "", "is a directory, not a file")]) from None
    except PermissionError:
        raise ScenarioError([Issue(file, 0, 0, "", "permission denied")]) from None
    except OSError as exc:
        raise ScenarioError([Issue(file, 0, 0, "", f"cannot be read: "
                                                    f"{exc.strerror or exc}")]) from None
    if len(data) > MAX_INPUT_BYTES:
        raise ScenarioError([Issue(file, 0, 0, "", f"too large: more than {MAX_INPUT_BYTES:,} "
                                                    "bytes; a scenario is a few kB")])
    return file, decode_yaml_bytes(data, file)


def load_scenario(path: str | os.PathLike[str], overrides: Sequence[str] = ()) -> LoadedScenario:
    """Read and validate a scenario file.

    Parameters
    ----------
    path : str or path-like
        The YAML file.
    overrides : sequence of str
        ``dotted.key=VALUE`` items applied before validation, see :func:`load_scenario_text`.

    Raises
    ------
    ScenarioError
        With every problem found; a file that cannot be read is one issue at 0:0.
    """
    file, text = read_yaml_file(path)
    return load_scenario_text(text, file=file, overrides=overrides)


def decode_yaml_bytes(data: bytes, file: str) -> str:
    """The text of a YAML file: UTF-8 (with or without a BOM), or UTF-16/32 with a BOM.

    Raises
    ------
    ScenarioError
        Bytes that are not UTF-8, at their line and column; NUL bytes without a BOM
        (UTF-16 or UTF-32 saved without one) are said to be so.
    """
    import codecs

    boms = ((codecs.BOM_UTF32_LE, "utf-32"), (codecs.BOM_UTF32_BE, "utf-32"),
            (codecs.BOM_UTF8, "utf-8-sig"), (codecs.BOM_UTF16_LE, "utf-16"),
            (codecs.BOM_UTF16_BE, "utf-16"))
    codec = next((name for bom, name in boms if data.startswith(bom)), "utf-8")
    try:
        return data.decode(codec)
    except UnicodeDecodeError as exc:
        head = data[: exc.start]
        line = head.count(b"\n") + 1
        col = len(head[head.rfind(b"\n") + 1:].decode("utf-8", errors="replace")) + 1
        if codec == "utf-8" and b"\x00" in data:
            why = "contains NUL bytes: UTF-16 or UTF-32 text without a byte-order mark?"
        else:
            why = f"not {codec.upper().replace('-SIG', '')} text ({exc.reason})"
        raise ScenarioError([Issue(file, line, col, "", f"{why} Save it as UTF-8"
                                   if why.endswith("?") else f"{why}; save it as UTF-8")]
                            ) from None
