"""Wrench-feasible workspace, capacity margin and wrench closure (``cdpr workspace``).

Modules (import them directly; this package imports nothing heavy):

- :mod:`~cdpr_cli.workspace.robot`    :class:`WorkspaceRobot`, the arrays a map needs
- :mod:`~cdpr_cli.workspace.margin`   compiled capacity-margin kernel (hyperplane shifting),
  :func:`capacity_margin`, :func:`closure_margin`, :func:`margin_of_matrices`
- :mod:`~cdpr_cli.workspace.grid`     :func:`build_grid`, :func:`compute_map`, :class:`WorkspaceMap`
- :mod:`~cdpr_cli.workspace.path`     :func:`check_path` (``--path``)
- :mod:`~cdpr_cli.workspace.settings` the ``workspace`` section merged with the flags
- :mod:`~cdpr_cli.workspace.io`       :func:`write_workspace` (HDF5, ``format = "cdpr-workspace"``)
- :mod:`~cdpr_cli.workspace.plots`    slices, 3-D region, path figures
- :mod:`~cdpr_cli.workspace.oracle`   LP / BVLS / SVD reference tests (slow; tests, benchmark)

Units: m, rad, N, N m. Margins are in N with moment components divided by a
characteristic length L (default the platform radius ``max |D_i,s|``).
"""
