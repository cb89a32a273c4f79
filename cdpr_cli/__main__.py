"""``python -m cdpr_cli`` runs the ``cdpr`` command."""

from cdpr_cli.cli.app import main

if __name__ == "__main__":
    main()
