"""The one error family of cdpr.

Every error the tool raises on purpose is a :class:`CdprError`; the CLI turns
them into a message on stderr and exit code 2, without a traceback. The leaves
carry their data as attributes so that callers can act on them.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass


class CdprError(Exception):
    """Base class of every error cdpr raises deliberately."""


@dataclass(frozen=True)
class Issue:
    """One problem found in an input file.

    Attributes
    ----------
    file : str
        Path of the file as given by the user (``"<string>"`` for text).
    line, col : int
        1-based position of the offending node; 0 when unknown.
    path : str
        Dotted path of the field, e.g. ``"robot.cables.3.base"``; ``""`` for the file.
    message : str
        What is wrong, in words.
    """

    file: str
    line: int
    col: int
    path: str
    message: str

    def __str__(self) -> str:
        where = f"{_printable(self.file)}:{self.line}:{self.col}"
        path, message = _printable(self.path), _printable(self.message)
        return f"{where}: {path}: {message}" if path else f"{where}: {message}"


def _printable(text: str) -> str:
    """``text`` with control characters (terminal escape sequences) and lone surrogates
    escaped, so that printing a key or file name from untrusted input cannot drive the
    terminal or fail to encode."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() and not 0xD800 <= ord(c) <= 0xDFFF
                   else repr(c)[1:-1] for c in text)


def printable_lines(text: str) -> str:
    """``text`` for a terminal: each line through the escaping of :class:`Issue` (control
    characters, terminal escape sequences and lone surrogates shown as escapes), the
    line breaks kept. For text built from files a user may not have written (a swept
    value, a ``summary.csv`` cell)."""
    return "\n".join(_printable(line) for line in text.split("\n"))


class ScenarioError(CdprError):
    """A scenario file (or an option standing in for one of its fields) is invalid.

    Attributes
    ----------
    issues : list of Issue
        Every problem found, in file order; all are reported at once.
    """

    def __init__(self, issues: Iterable[Issue]) -> None:
        self.issues = sorted(issues, key=lambda i: (i.file, i.line, i.col, i.path))
        super().__init__("\n".join(str(i) for i in self.issues))


class UnknownNameError(CdprError, KeyError):
    """A name looked up in a registry (allocator, solver, format, ...) does not exist.

    Attributes
    ----------
    kind : str
        What was looked up, e.g. ``"allocator"``.
    name : str
        The name asked for.
    available : tuple of str
        The valid names, sorted.
    """

    def __init__(self, kind: str, name: str, available: Sequence[str]) -> None:
        self.kind = kind
        self.name = name
        self.available = tuple(sorted(available))
        super().__init__(f"unknown {kind} {name!r}; available: {', '.join(self.available)}")

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class UnsupportedRobotError(CdprError, ValueError):
    """A method works only for some robots (e.g. ``polygon`` needs exactly 8 cables)."""


class ResultsFileError(CdprError):
    """A results or workspace file cannot be read or is not what was expected.

    Attributes
    ----------
    path : str
        The file.
    reason : str
        Why it was refused.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: {reason}")


class OutputError(CdprError):
    """An output path cannot be written safely (it is a device, a folder, an input, ...).

    Attributes
    ----------
    path : str
        The output path as given.
    reason : str
        Why it was refused.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: {reason}")


class IncompatibleRunsError(CdprError):
    """Runs given to ``compare`` do not share what a comparison needs.

    Attributes
    ----------
    differences : list of str
        One sentence per difference found.
    """

    def __init__(self, differences: Sequence[str]) -> None:
        self.differences = list(differences)
        super().__init__("runs cannot be compared:\n  " + "\n  ".join(self.differences))


class PluginError(CdprError):
    """An installed plugin (an entry point of ``cdpr.allocators`` / ``cdpr.controllers``)
    failed to load, has the wrong signature, or raised.

    Attributes
    ----------
    name : str
        The plugin's entry-point name.
    package : str
        The distribution that installed it.
    reason : str
        What went wrong.
    """

    def __init__(self, name: str, package: str, reason: str) -> None:
        self.name, self.package, self.reason = name, package, reason
        super().__init__(f"plugin {name!r} (package {package}): {reason}")
