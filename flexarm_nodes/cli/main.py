"""`flexarm` entry point: one command, many subcommands.

Each subcommand lives in its own module here exposing ``register(subparsers)``, which adds a
parser whose ``func(args) -> int`` does the work. Exit codes (DESIGN §7): 0 success, 1 the job
ran but failed its goal, 2 bad input (one-line reason on stderr).
"""
from __future__ import annotations

import argparse
import importlib
import sys

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.runtime.env import apply_ros_defaults

# subcommand modules, in help order; a module that is not there yet is skipped
SUBCOMMANDS = (
    'demo', 'robots', 'bringup', 'goal', 'record', 'play', 'bag', 'report', 'identify',
    'plan', 'execute', 'tune', 'cascade', 'peers',
)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit code 2
        self.exit(2, f'{self.prog}: error: {message}\n')


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog='flexarm', description='flexible-arm motion without ringing')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND', parser_class=_Parser)
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f'flexarm_nodes.cli.cmd_{name}')
        except ModuleNotFoundError as err:
            if err.name == f'flexarm_nodes.cli.cmd_{name}':
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    apply_ros_defaults()
    parser = build_parser()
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
