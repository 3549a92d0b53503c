"""Subcommands of ``drill-sim`` that live outside ``cli.py`` (one module per job).

Each module defines ``register(subparsers)`` adding its parser(s) with ``set_defaults(func=...)``;
the function returns an exit code (0 ok, 2 invalid input) and prints errors as
``drill-sim: error: <message>`` on stderr, never a traceback.
"""
