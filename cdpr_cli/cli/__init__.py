"""The ``cdpr`` command: one module per subcommand; they parse, call the package and report."""
