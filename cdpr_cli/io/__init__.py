"""Results files: the HDF5 writer of a run, its reader and the time-series export.

- :mod:`cdpr_cli.io.writer`  streams a run into a ``cdpr-results`` HDF5 file
- :mod:`cdpr_cli.io.reader`  :func:`read_results` loads one back as :class:`RunResults`
- :mod:`cdpr_cli.io.export`  one row per sample, to CSV or JSON

``read_results`` and ``RunResults`` are re-exported here, but lazily: importing
this package does not load numpy or h5py.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from cdpr_cli.io.reader import RunResults, read_results

__all__ = ["RunResults", "read_results"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from cdpr_cli.io import reader

        return getattr(reader, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
