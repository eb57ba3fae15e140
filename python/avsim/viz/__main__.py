"""Entry point of ``python -m avsim.viz``: dispatches to a subcommand module, imported lazily."""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from avsim.viz import SUBCOMMANDS


class _HelpWithDefaults(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Each option's default in ``--help``, except where there is none to show (None)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        return action.help if action.default is None else super()._get_help_string(action)


def plain_text(doc: str | None) -> str:
    """A docstring as ``--help`` shows it: without reStructuredText markup (````x````, ``:mod:`x```)."""
    return re.sub(r":\w+:`([^`]+)`", r"\1", doc or "").replace("``", "")


def _usage() -> str:
    names = ", ".join(SUBCOMMANDS)
    return f"usage: python -m avsim.viz {{{names}}} [options]   (python -m avsim.viz SUBCOMMAND --help)"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in SUBCOMMANDS:
        print(f"unknown subcommand '{name}'\n{_usage()}", file=sys.stderr)
        return 2
    try:
        module = importlib.import_module(SUBCOMMANDS[name])
    except ModuleNotFoundError as err:
        if err.name != SUBCOMMANDS[name]:
            raise
        print(f"subcommand '{name}' is not available in this build", file=sys.stderr)
        return 2
    parser = argparse.ArgumentParser(
        prog=f"python -m avsim.viz {name}",
        description=plain_text(module.__doc__),
        formatter_class=_HelpWithDefaults,
    )
    module.add_arguments(parser)
    return int(module.run(parser.parse_args(rest)) or 0)


if __name__ == "__main__":
    sys.exit(main())
