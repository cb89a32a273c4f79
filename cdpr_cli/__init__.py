"""cdpr: simulation and control of cable-driven parallel robots.

The package is laid out one concept per folder:

- ``scenario/``  validated YAML scenario files (pydantic models, loader with positions)
- ``model/``     geometry (wrench matrix) and rigid-body dynamics of the platform
- ``trajectory`` reference paths with exact derivatives
- ``control``    sliding-mode control law
- ``allocation/`` tension distribution, one module per allocator, name-keyed registry
- ``sim/``       integrator, closed-loop runner, sweeps
- ``io/``        HDF5 results (streamed), CSV export
- ``report/``    ME/RMSE tables and figures
- ``workspace/`` wrench-feasible workspace and capacity margin
- ``cli/``       the ``cdpr`` command: parses, calls, reports

Importing the package is cheap: the numeric stack loads only when used.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
