"""Every option of every command says what it does in --help, and says only what that
command has: an option added without a help text, or a help text naming an option its
command does not take, fails here."""

from __future__ import annotations

import argparse
import re

import pytest

from entry_cosim.cli.main import COMMANDS, _parser


def _commands() -> dict[str, argparse.ArgumentParser]:
    sub = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_command_is_listed():
    assert set(_commands()) == set(COMMANDS)


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_option_has_a_help_text(command):
    parser = _commands()[command]
    missing = [a.option_strings[0] if a.option_strings else a.dest for a in parser._actions
               if not a.help or a.help == argparse.SUPPRESS]
    assert not missing, f"{command}: options without help: {', '.join(missing)}"
    short = [a.option_strings[0] for a in parser._actions
             if a.option_strings and len(a.help.split()) < 2]
    assert not short, f"{command}: a one-word help says little: {', '.join(short)}"


@pytest.mark.parametrize("command", list(COMMANDS))
def test_help_names_only_options_its_command_has(command):
    parser = _commands()[command]
    own = {s for a in parser._actions for s in a.option_strings}
    for a in parser._actions:
        if not a.option_strings:
            continue
        # a named option of this command, or of another one named as such ("run: --x")
        named = set(re.findall(r"(?<![\w-])--[a-z][a-z-]*[a-z]", a.help or ""))
        foreign = {n for n in named - own if not re.search(
            rf"\b(run|mc|sweep|build|check|export-ssp|export-fmu|reference)\b[^.;()]*{n}",
            a.help)}
        assert not foreign, f"{command} {a.option_strings[0]}: names {sorted(foreign)}"


def test_export_ssp_plant_interface_says_what_the_ssp_records():
    """export-ssp runs no plant: its --plant-interface records a choice in the SSP (it once
    pointed to --me-rtol and --me-method, which export-ssp does not take)."""
    action = next(a for a in _commands()["export-ssp"]._actions
                  if "--plant-interface" in a.option_strings)
    assert "SSP" in action.help and "--me-" not in action.help
    run_help = next(a for a in _commands()["run"]._actions
                    if "--plant-interface" in a.option_strings).help
    assert "--me-rtol" in run_help
