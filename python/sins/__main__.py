"""``python -m sins <command> ...`` (also installed as the ``sins`` script): the entry point. The
commands and their dispatcher are :mod:`sins.commands`."""
from __future__ import annotations

import sys

from .commands import COMMANDS, build_parser, main

__all__ = ["COMMANDS", "build_parser", "main"]

if __name__ == "__main__":
    sys.exit(main())
