"""One registry shape for every family (allocators, controllers, plant dynamics, cable
models, sensing).

An :class:`Entry` holds a family member's name, its options model and, by reference
(``"module:attribute"``, imported on first use so that validating a scenario never loads
numba), its compiled kernel and the ``setup`` that turns the run plan into the kernel's
parameters. Families add their capability flags as fields of a subclass. A
:class:`Registry` resolves a name once (:meth:`Registry.get`); an unknown name raises
:class:`~cdpr_cli.errors.UnknownNameError` listing what exists, plugins included.

Plugins: an installed package may add members to a family through an entry-point
group (``cdpr.allocators``, ``cdpr.controllers``); see :mod:`cdpr_cli.plugins`. Scenario
files only ever name a member; they never name an import path.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

from cdpr_cli.errors import UnknownNameError


def resolve(ref: str) -> Any:
    """The object named by ``"package.module:attribute"``."""
    module, _, attr = ref.partition(":")
    return getattr(importlib.import_module(module), attr)


@dataclass(frozen=True)
class Entry:
    """What a registry knows of one family member.

    Attributes
    ----------
    name : str
        The key in scenario files and on the command line.
    summary : str
        One line for help texts and docs.
    kernel : str
        ``"module:function"`` of the compiled kernel the closed loop calls (empty for
        members that run at Python level).
    setup : str
        ``"module:function"`` building the kernel's parameters from the run plan (empty
        when the family's shared setup is enough).
    options : type or None
        Pydantic model of its scenario options.
    plugin : str or None
        The distribution that installed it (``None`` for built-ins).
    user : object
        A plugin's compiled function, handed to the family's plugin kernel (``None`` for
        built-ins).
    user_ref : str
        Its ``"module:attribute"`` (empty for built-ins).
    """

    name: str
    summary: str
    kernel: str = ""
    setup: str = ""
    options: type | None = None
    plugin: str | None = None
    user: Any = None
    user_ref: str = ""

    def load_kernel(self) -> Any:
        """The compiled kernel (imports its module)."""
        return resolve(self.kernel)

    def load_setup(self) -> Callable[..., Any]:
        """The setup function (imports its module)."""
        setup: Callable[..., Any] = resolve(self.setup)
        return setup


E = TypeVar("E", bound=Entry)


@dataclass
class Registry(Generic[E]):
    """A family's members by name.

    Parameters
    ----------
    family : str
        What a member is called in messages (``"allocator"``).
    entries : list of Entry
        The built-ins, in the order listings show them.
    group : str or None
        The entry-point group plugins of this family are found under.
    plugin_entry : callable or None
        Turns a loaded plugin (:class:`cdpr_cli.plugins.Plugin`) into an entry.
    """

    family: str
    entries: list[E]
    group: str | None = None
    plugin_entry: Callable[[Any], E] | None = None
    _by_name: dict[str, E] = field(default_factory=dict, init=False, repr=False)
    _plugins_loaded: bool = field(default=False, init=False, repr=False)

    def __post_init__(self) -> None:
        for e in self.entries:
            if e.name in self._by_name:
                raise ValueError(f"{self.family} {e.name!r} registered twice")
            self._by_name[e.name] = e

    def _all(self) -> dict[str, E]:
        if not self._plugins_loaded and self.group is not None and self.plugin_entry is not None:
            self._plugins_loaded = True
            from cdpr_cli.plugins import discover

            for plugin in discover(self.group):
                if plugin.name not in self._by_name:  # a built-in name cannot be replaced
                    self._by_name[plugin.name] = self.plugin_entry(plugin)
        return self._by_name

    def builtins(self) -> list[str]:
        """Names of the built-in members, in registry order (no plugin lookup)."""
        return [e.name for e in self.entries]

    def get(self, name: str) -> E:
        """The entry called ``name``; UnknownNameError listing every valid name otherwise."""
        if name in self._by_name:
            return self._by_name[name]
        found = self._all()
        try:
            return found[name]
        except KeyError:
            raise UnknownNameError(self.family, name, list(found)) from None

    def find(self, name: str) -> E | None:
        """The entry called ``name``, or None (for names read from a results file, which
        another version or installation may have written)."""
        return self._all().get(name)

    def names(self) -> list[str]:
        """Names of all members, built-ins first, then plugins."""
        return list(self._all())

    def __iter__(self) -> Iterator[E]:
        return iter(self._all().values())

    def __contains__(self, name: object) -> bool:
        return name in self._all()
