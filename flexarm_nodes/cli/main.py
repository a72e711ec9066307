"""`flexarm` entry point: one command, many subcommands.

Each subcommand lives in its own module here exposing ``register(subparsers)``, which adds a
parser whose ``func(args) -> int`` does the work. Exit codes (docs/architecture.md, Layers):
0 success, 1 the job ran but failed its goal, 2 bad input (one-line reason on stderr).
"""
from __future__ import annotations

import argparse
import importlib
import sys

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.runtime.env import apply_ros_defaults

# subcommand modules (flexarm_nodes.cli.cmd_<name>, '-' spelt '_'), in help order; every one
# must exist
SUBCOMMANDS = (
    'demo', 'robots', 'bringup', 'goal', 'record', 'play', 'view', 'bag', 'report', 'identify',
    'identify-dynamics', 'calibrate-shaper', 'plan', 'execute', 'sweep', 'tune', 'cascade',
    'peers', 'param', 'topic',
)


class MissingSubcommandError(ImportError):
    """A module named in SUBCOMMANDS is not installed (a broken install, never skipped)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit code 2
        self.exit(2, f'{self.prog}: error: {message}\n')


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog='flexarm', description='flexible-arm motion without ringing')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND', parser_class=_Parser)
    for name in SUBCOMMANDS:
        target = f'flexarm_nodes.cli.cmd_{name.replace("-", "_")}'
        try:
            module = importlib.import_module(target)
        except ModuleNotFoundError as err:
            if err.name == target:
                raise MissingSubcommandError(
                    f'subcommand {name!r}: module {target} is not installed') from err
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    apply_ros_defaults()
    try:
        parser = build_parser()
    except MissingSubcommandError as err:  # one line, not a traceback
        print(f'flexarm: broken install: {err}', file=sys.stderr)
        return 1
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if not getattr(args, 'func', None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ConfigError as err:
        print(f'flexarm {args.command}: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `flexarm robots tudora3 | head -3`
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == '__main__':
    sys.exit(main())
