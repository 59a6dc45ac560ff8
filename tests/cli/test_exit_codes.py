"""Every exit code README.md's table documents (0, 1, 2, 130), each asserted here, and each
branch of the command line's error handler (cli/main.py run_cli): ConfigurationError and
FmuLoadError -> 2, any other EntryCosimError -> 1, KeyboardInterrupt -> 130, an OSError
naming its file -> 2 and one naming none -> 1, anything else -> 1 with one line "internal
error" (the traceback with ENTRY_COSIM_DEBUG=1), argparse's own -> 2 (--help: 0). The
handler is reached through a command whose work raises (the command itself is replaced);
as its own process, main() ends with the same code."""

from __future__ import annotations

import errno
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from entry_cosim.cli import main as cli_main
from entry_cosim.cli.main import (EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_TERMINATED,
                                  EXIT_USAGE, run_cli)
from entry_cosim.cli.outcome import Terminated
from entry_cosim.errors import (ComponentError, ConfigurationError, CosimulationError,
                                EntryCosimError, FmuLoadError)

ROOT = Path(__file__).resolve().parents[2]


def test_the_readme_table_is_the_four_codes_of_the_cli():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    table = text.split("## Exit codes", 1)[1].split("\n## ", 1)[0]
    codes = [int(c) for c in re.findall(r"^\| (\d+) \|", table, flags=re.M)]
    assert codes == [0, 1, 2, 130, 143]
    assert (EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED, EXIT_TERMINATED) == (
        0, 1, 2, 130, 143)
    # and each is asserted below, for the reason the table gives
    assert set(codes) == {code for code, _exc, _line in BRANCHES} | {EXIT_OK}


def _raising(exc):
    def handler(args):
        raise exc
    return handler


BRANCHES = [
    (EXIT_USAGE, ConfigurationError("plant.mass_factor = -1: must be > 0"),
     "entry-cosim build: error: plant.mass_factor = -1: must be > 0"),
    (EXIT_USAGE, FmuLoadError("x.fmu: is not an FMU"), "entry-cosim build: error: x.fmu: is not an FMU"),
    (EXIT_FAILED, EntryCosimError("every run failed"), "entry-cosim build: error: every run failed"),
    (EXIT_FAILED, CosimulationError(12.5, [ComponentError("plant", "fmi2DoStep", 3, ["nan"])]),
     "entry-cosim build: error: co-simulation failed at t = 12.5 s:"),
    (EXIT_INTERRUPTED, KeyboardInterrupt(), "interrupted"),
    (EXIT_TERMINATED, Terminated(signal.SIGTERM), "terminated (SIGTERM)"),
    (EXIT_USAGE, FileNotFoundError(errno.ENOENT, "No such file or directory", "/no/such/x.toml"),
     "entry-cosim build: error: /no/such/x.toml: No such file or directory"),
    (EXIT_FAILED, OSError(errno.ENOSPC, "No space left on device"),
     "entry-cosim build: error: No space left on device"),
    (EXIT_FAILED, ValueError("boom\nsecond line"),
     "entry-cosim build: internal error: ValueError: boom | second line (please report it; "
     "ENTRY_COSIM_DEBUG=1 shows the traceback)"),
]


@pytest.mark.parametrize("code,exc,line", BRANCHES,
                         ids=["configuration", "fmu-load", "entry-cosim-error", "cosimulation",
                              "interrupt", "terminated", "oserror-with-file", "oserror-without-file",
                              "internal-error"])
def test_each_branch_of_the_error_handler(monkeypatch, capsys, tmp_path, code, exc, line):
    """One line on stderr (a failed flight: that line, then each component's error under
    it), nothing on stdout, the code of README's table."""
    monkeypatch.delenv("ENTRY_COSIM_DEBUG", raising=False)
    monkeypatch.setitem(cli_main.COMMANDS, "build",
                        (cli_main.COMMANDS["build"][0], _raising(exc)))
    assert run_cli(["build", "--out", str(tmp_path)]) == code
    out, err = capsys.readouterr()
    lines = err.strip().splitlines()
    assert out == "" and lines[0].startswith(line), err
    if isinstance(exc, CosimulationError):
        # each further line of the message indented under the headline (cli/main.py _lines)
        assert lines[1:] == ["  plant: fmi2DoStep returned error", "  nan"]
    else:
        assert len(lines) == 1, err
    assert "Traceback" not in err


def test_internal_error_with_debug_raises_for_its_traceback(monkeypatch, tmp_path):
    monkeypatch.setenv("ENTRY_COSIM_DEBUG", "1")
    monkeypatch.setitem(cli_main.COMMANDS, "build",
                        (cli_main.COMMANDS["build"][0], _raising(ValueError("boom"))))
    with pytest.raises(ValueError, match="boom"):
        run_cli(["build", "--out", str(tmp_path)])
    # a user's mistake stays one line even with debugging on
    monkeypatch.setitem(cli_main.COMMANDS, "build",
                        (cli_main.COMMANDS["build"][0], _raising(ConfigurationError("bad"))))
    assert run_cli(["build", "--out", str(tmp_path)]) == EXIT_USAGE


def test_argparse_own_exits(capsys):
    assert run_cli(["run", "--no-such-option"]) == EXIT_USAGE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--no-such-option" in err[0]
    assert run_cli(["--help"]) == EXIT_OK
    assert "exit codes" in capsys.readouterr().out
    assert run_cli([]) == EXIT_USAGE


_CHILD = """
import os, sys
from entry_cosim import errors
from entry_cosim.cli import main as m
exc = {exc}
def handler(args):
    raise exc
m.COMMANDS["build"] = (m.COMMANDS["build"][0], handler)
m.main(["build", "--out", sys.argv[1]])
"""


@pytest.mark.parametrize("code,exc,debug", [
    (EXIT_INTERRUPTED, "KeyboardInterrupt()", False),
    (EXIT_USAGE, "errors.ConfigurationError('bad')", False),
    (EXIT_FAILED, "errors.EntryCosimError('failed')", False),
    (EXIT_FAILED, "ValueError('boom')", False),
    (EXIT_FAILED, "ValueError('boom')", True),
], ids=["interrupt", "usage", "failed", "internal", "internal-debug"])
def test_as_its_own_process_main_ends_with_that_code(tmp_path, code, exc, debug):
    """main() ends the process with os._exit(code) after flushing: the code the shell sees.
    With ENTRY_COSIM_DEBUG=1 an internal error leaves with Python's traceback (status 1)."""
    env = {k: v for k, v in os.environ.items() if k != "ENTRY_COSIM_DEBUG"}
    if debug:
        env["ENTRY_COSIM_DEBUG"] = "1"
    proc = subprocess.run([sys.executable, "-c", _CHILD.format(exc=exc), str(tmp_path)],
                          capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == code, proc.stderr
    assert ("Traceback" in proc.stderr) == debug
    if not debug:
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr


def _swallowing(code_or_exc):
    """A command whose work is interrupted by Ctrl-C and, as a pythonfmu FMU does (its Python
    runs in this interpreter; pythonfmu catches the KeyboardInterrupt and returns
    fmi2Fatal), turns the interrupt into a failure: returned (exit code 1) or raised."""
    def handler(args):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)  # the handler runs here
        except KeyboardInterrupt:
            if isinstance(code_or_exc, int):
                print("error: co-simulation failed: plant: fmi2DoStep returned fatal",
                      file=sys.stderr)
                return code_or_exc
            raise code_or_exc from None
        return EXIT_OK
    return handler


@pytest.mark.parametrize("outcome", [EXIT_FAILED, CosimulationError(1.0, [])],
                         ids=["returned", "raised"])
def test_a_failure_that_was_a_ctrl_c_is_the_interrupt(monkeypatch, capsys, tmp_path, outcome):
    monkeypatch.setitem(cli_main.COMMANDS, "build",
                        (cli_main.COMMANDS["build"][0], _swallowing(outcome)))
    assert run_cli(["build", "--out", str(tmp_path)]) == EXIT_INTERRUPTED
    assert capsys.readouterr().err.strip().splitlines()[-1] == "interrupted"
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # put back


@pytest.mark.fmu
def test_ctrl_c_during_a_pythonfmu_flight_exits_130(fmu_dir, tmp_path):
    """The real thing: `entry-cosim run` of the pythonfmu pair at h = 1 ms (minutes of
    flight), SIGINT after 5 s. pythonfmu turns the KeyboardInterrupt raised inside the
    slave's doStep (or getReal, setReal) into fmi2Fatal; before the fix this was exit 1,
    "co-simulation failed ... KeyboardInterrupt()". Now: 130, "interrupted" last, the
    partial flight written."""
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "entry_cosim.cli", "run", "--fmu-dir",
                             str(fmu_dir), "--comm-step", "0.001", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(5.0)
        assert proc.poll() is None  # still flying
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == EXIT_INTERRUPTED, err
    assert err.strip().splitlines()[-1] == "interrupted"
    assert "Traceback" not in err
