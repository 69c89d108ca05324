"""The ``riverice`` command line.

Each subcommand is a module ``riverice.cli.<name>`` defining ``HELP`` (one line),
``add_arguments(parser)`` and ``run(args) -> int``. To add one, write the module:
:data:`COMMANDS` is discovered from the package (underscored names are private).
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys


def _discover_commands() -> tuple[str, ...]:
    """Names of the subcommand modules in this package (those defining ``HELP``)."""
    names = []
    for info in pkgutil.iter_modules(__path__):
        if not info.name.startswith("_"):
            names.append(info.name)
    return tuple(sorted(names))


COMMANDS: tuple[str, ...] = _discover_commands()


def _command_module(name: str):
    return importlib.import_module(f"riverice.cli.{name}")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    import riverice

    parser = argparse.ArgumentParser(
        prog="riverice",
        description="SPH simulation of river ice dynamics (SI units).",
        epilog="exit status: 0 success; 1 bad input or a file that cannot be read or "
        "written, or a check that did not pass (verify: a case failed; compare-searches: "
        "the pair sets differ); 2 bad command line; 3 the simulation failed (FAILED.txt in "
        "the output folder); 4 a sweep member failed; 130 interrupted (Ctrl-C)",
    )
    parser.add_argument("--version", action="version",
                        version=f"riverice {getattr(riverice, '__version__', 'unknown')}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        mod = _command_module(name)
        p = sub.add_parser(name.replace("_", "-"), help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run, _parser=p)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Warnings as one line each, in the command's own voice (no source line)."""
    print(f"riverice: warning: {message}", file=sys.stderr if file is None else file)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``riverice`` command; returns the exit status."""
    import warnings

    warnings.showwarning = _show_warning
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # in the voice of the part they were given to, whose usage says what it takes
        given = [*(sys.argv[1:] if argv is None else argv)]  # (`list` is our subcommand)
        command = getattr(args, "command", None)
        before = (command in given and extra[0] in given
                  and given.index(extra[0]) < given.index(command))
        target = parser if before else getattr(args, "_parser", parser)
        target.error(f"unrecognized arguments: {' '.join(extra)}")
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args) or 0)
    except BrokenPipeError:
        # The reader of our output went away (``riverice list | head``): not an error of
        # the command. Point stdout at devnull so that the interpreter's final flush at
        # exit does not raise again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (ValueError, OSError) as exc:  # bad input, or a file that cannot be read/written
        print(f"riverice {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # before a run started (imports, set-up): nothing to keep
        print(f"riverice {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
