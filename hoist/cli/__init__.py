"""The ``hoist`` command: run the models, print frequencies, resolve scenarios, validate.

One module per command (:mod:`hoist.cli.run`, ``freqs``, ``scenario``, ``validate``,
``importer`` (``hoist import``), ``suite``, ``sweep``, ``uncertainty``, ``study``), each
with a ``register(commands)`` that adds its parser; the option groups they share are
declared once in :mod:`hoist.cli.options`.

Exit codes: 0 ok, 1 a check failed or a run did not complete, 2 bad input, 128 + N
after signal N (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import traceback
import warnings

from hoist.core import interrupt
from hoist.core.errors import EXIT_BAD_INPUT, EXIT_FAILED, HoistError, SimulationError

#: set (to anything but "" or "0") for the traceback of an unexpected error, as --debug
DEBUG_VARIABLE = "HOIST_DEBUG"


def commands() -> tuple:
    """The command modules, in the order ``hoist --help`` lists them (imported here, not
    with this module: an interrupt during their imports is then handled by :func:`main`)."""
    from hoist.cli import freqs, importer, run, scenario, study, suite, sweep, uncertainty, validate

    return (run, freqs, scenario, validate, importer, suite, sweep, uncertainty, study)


def build_parser() -> argparse.ArgumentParser:
    """The parser of the ``hoist`` command with every subcommand."""
    parser = argparse.ArgumentParser(
        prog="hoist",
        description=(
            "Longitudinal vibration of two parallel hoisting ropes of time-varying length "
            "(Wang et al. 2015): Galerkin model, lumped multibody model, cross-validation."
        ),
        epilog=(
            "Exit codes: 0 ok, 1 check failed or run incomplete, 2 bad input, "
            "130/143/129 stopped by SIGINT/SIGTERM/SIGHUP (no verdict)."
        ),
    )
    parser.add_argument(
        "--debug",
        action="store_true",
        help=f"show the traceback of an unexpected error (also {DEBUG_VARIABLE}=1)",
    )
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in commands():
        command.register(subparsers)
    return parser


def _stream_closed(fd: int) -> bool:
    try:
        os.fstat(fd)
    except OSError:
        return True
    return False


def _replace_closed_streams() -> bool:
    """Put the null device where the shell closed standard output or error (``>&-``,
    ``2>&-``), so that no later file takes their descriptor and no write to them fails;
    returns whether standard output was closed."""
    closed = {}
    for fd, name in ((1, "stdout"), (2, "stderr")):
        descriptor_closed = _stream_closed(fd)
        closed[name] = getattr(sys, name) is None or descriptor_closed
        if descriptor_closed:
            os.dup2(os.open(os.devnull, os.O_WRONLY), fd)
        if closed[name]:
            # the descriptor may now belong to a file Python opened at start-up: write
            # to a null device of its own
            setattr(sys, name, open(os.devnull, "w"))  # noqa: SIM115 (for the process)
    return closed["stdout"]


def _warning_line(message, category, filename, lineno, line=None) -> str:
    """A Python warning (numpy's overflow, say) as one line of standard error, not the
    standard two with the source line."""
    return (
        f"hoist: warning: {category.__name__}: {message} ({os.path.basename(filename)}:{lineno})\n"
    )


def _debugging(args: argparse.Namespace | None) -> bool:
    return bool(getattr(args, "debug", False)) or os.environ.get(DEBUG_VARIABLE, "") not in (
        "",
        "0",
    )


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``hoist`` command.

    Exit codes: 0 ok, 1 a check failed or a run did not complete, 2 bad input, and the
    shell's 128 + N after signal N stopped the command (130 SIGINT, 143 SIGTERM, 129
    SIGHUP; 141 when the reader of the output went away). An unexpected error is one
    line and exit 1; ``--debug`` or ``HOIST_DEBUG=1`` show its traceback. A closed
    standard error never stops a command; a closed standard output is exit 1 only for
    the commands whose output it is (``scenario``, ``freqs``).
    """
    stdout_closed = _replace_closed_streams()
    warnings.formatwarning = _warning_line
    interrupt.reset()
    args = None
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if stdout_closed and getattr(args, "prints_result", False):
            print(
                f"hoist: error: standard output is closed; 'hoist {args.command}' writes its "
                "result there",
                file=sys.stderr,
            )
            return EXIT_FAILED
        # called as the program (no argv): from the verdict to the process's exit, a
        # stop signal changes nothing (see interrupt.stop_requests)
        with interrupt.stop_requests(through_exit=argv is None):
            code = args.func(args)
            sys.stdout.flush()  # a full disk or a closed pipe shows here, not at exit
            if code < 128:
                # a stop whose raise the interpreter dropped: no exit 0 after it
                interrupt.check()
        return code
    except interrupt.Interrupted as stop:
        print(f"hoist: {stop}; stopped without a verdict", file=sys.stderr)
        return stop.exit_code
    except KeyboardInterrupt:
        print("hoist: interrupted; stopped without a verdict", file=sys.stderr)
        return 128 + signal.SIGINT
    except BrokenPipeError:
        # the reader (e.g. head) went away: end quietly, as other command-line tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    except SimulationError as exc:
        if _debugging(args):
            traceback.print_exc()
        print(f"hoist: run failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except HoistError as exc:
        print(f"hoist: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        # the system refused a read or write the checks could not foresee (disk full)
        where = f" '{exc.filename}'" if exc.filename else " (standard output)"
        print(f"hoist: error: cannot write{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_FAILED
    except Exception as exc:
        if _debugging(args):
            raise
        print(
            f"hoist: internal error: {type(exc).__name__}: {exc} (the traceback: --debug or "
            f"{DEBUG_VARIABLE}=1)",
            file=sys.stderr,
        )
        return EXIT_FAILED
