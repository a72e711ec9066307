"""`flexarm` lists exactly the subcommands it has; a missing subcommand module is an error."""
from __future__ import annotations

import pytest

from flexarm_nodes.cli import main as cli_main


def test_every_listed_subcommand_is_registered():
    parser = cli_main.build_parser()
    sub = next(a for a in parser._actions if a.dest == 'command')
    assert list(sub.choices) == list(cli_main.SUBCOMMANDS)


@pytest.mark.parametrize('name', ['plan', 'execute'])
def test_plan_and_execute_are_offered(name):
    assert name in cli_main.SUBCOMMANDS


def test_a_missing_subcommand_module_is_exit_1_one_line(monkeypatch, capsys):
    monkeypatch.setattr(cli_main, 'SUBCOMMANDS', ('robots', 'nosuch'))
    assert cli_main.main(['robots']) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["flexarm: broken install: subcommand 'nosuch': module "
                   'flexarm_nodes.cli.cmd_nosuch is not installed']
