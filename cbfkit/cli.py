"""Command line.

``python -m cbfkit reproduce NAME [--json] [--save-trajectories DIR] [--force]`` runs one
experiment; ``python -m cbfkit certify CONTROLLER --scenarios N --seed S [--scheduler ADDR]
[--json]`` runs the randomized safety campaign of :mod:`cbfkit.certify`.

Failures are one line on stderr: exit code 2 for a user error (bad argument, unusable output
folder, existing file without ``--force``), 1 for a failure during the run (solver error, file
system error, output not writable), 130 when interrupted (Ctrl-C). The output folder is checked
before anything is computed, and files are written only after the computation, atomically
(:mod:`cbfkit.papers.output`).

The experiments are those of the reproduction layer's registry, :mod:`cbfkit.papers.registry`,
and the ``claims`` command is :mod:`cbfkit.papers.claims`'s, both imported when a command needs it (so ``import cbfkit.cli`` loads no paper module).

The computation runs in a forked child process that ignores SIGINT; the parent waits for it.
CasADi's IPOPT interface catches SIGINT inside a solve (and then carries on), so an interrupt
handled inside the computing process can be lost. Here the first Ctrl-C reaches the waiting
parent, which terminates the child, discards the staged files and exits with 130.
"""
from __future__ import annotations

import argparse
import io
import json
import multiprocessing as mp
import os
import signal
import sys

from . import __version__, tables
from .errors import CbfkitError

EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPT = 1, 2, 130


def _json_default(o):
    try:
        import numpy as np
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"not JSON serialisable: {type(o)}")


class _Failure(Exception):
    """A one-line failure with its exit code."""

    def __init__(self, message: str, code: int = EXIT_FAILURE):
        super().__init__(" ".join(str(message).split()))
        self.code = code


def _one_line(e: BaseException) -> str:
    msg = " ".join(str(e).split())
    return msg if isinstance(e, CbfkitError) else f"{type(e).__name__}: {msg}"


def _child(conn, job, args) -> None:
    """Run ``job(*args)`` in the child; send ``("ok", result)`` or ``("error", message)``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # the parent handles Ctrl-C
    try:
        out = ("ok", job(*args))
    except BaseException as e:                         # noqa: BLE001 - reported as one line
        out = ("error", _one_line(e))
    try:
        conn.send(out)
    finally:
        conn.close()


def run_isolated(job, *args):
    """``job(*args)`` in a forked child process (see the module docstring).

    Returns the job's result; raises :class:`_Failure` if it raised or died, and lets the
    parent's ``KeyboardInterrupt`` through after terminating the child.
    """
    ctx = mp.get_context("fork")
    reader, writer = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(writer, job, args), daemon=False)
    proc.start()
    writer.close()
    try:
        try:
            status, value = reader.recv()
        except EOFError:
            proc.join()
            raise _Failure(f"the computation died (exit code {proc.exitcode})") from None
        proc.join()
    except BaseException:
        signal.signal(signal.SIGINT, signal.SIG_IGN)   # a second Ctrl-C must not break cleanup
        if proc.is_alive():
            proc.terminate()
            proc.join(5.0)
            if proc.is_alive():
                proc.kill()
                proc.join()
        raise
    finally:
        reader.close()
    if status != "ok":
        raise _Failure(value)
    return value


def _reproduce_job(name: str, tdir):
    from .papers.registry import get

    rows = get(name)(save_trajectories=tdir)
    return rows, ({} if tdir is None else tdir.files)


def _certify_job(controller: str, n: int, seed: int, scheduler: str | None, jobs: int):
    from .certify import run_campaign

    return run_campaign(controller, n, seed, scheduler=scheduler, n_jobs=jobs).as_dict()


def _emit(text: str) -> None:
    """Write ``text`` to stdout; a failed write (full disk, closed pipe) is a failure."""
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except OSError as e:
        try:   # keep the interpreter's final flush quiet
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
            os.close(devnull)
        except (OSError, ValueError):
            pass
        raise _Failure(f"cannot write the output to stdout ({e.strerror or type(e).__name__})") from None


def _rows_text(rows: list[dict], as_json: bool) -> str:
    buf = io.StringIO()
    if as_json:
        for r in rows:
            buf.write(json.dumps(r, default=_json_default) + "\n")
    else:
        print(tables.text(rows), file=buf)
    return buf.getvalue()


def _int_at_least(lo: int):
    """An argparse type: an integer >= ``lo`` (one line from argparse otherwise)."""
    def parse(s: str) -> int:
        try:
            v = int(s)
        except ValueError:
            v = None
        if v is None or v < lo:
            raise argparse.ArgumentTypeError(f"must be an integer >= {lo}, got {s!r}")
        return v
    return parse


_positive_int, _seed = _int_at_least(1), _int_at_least(0)


def _scheduler(s: str) -> str:
    if not s.startswith(("tcp://", "tls://")) or len(s) <= len("tcp://"):
        raise argparse.ArgumentTypeError(f"must be a Dask scheduler address tcp://HOST:PORT, got {s!r}")
    return s


def _parser() -> argparse.ArgumentParser:
    from .certify import CONTROLLERS
    from .papers import claims
    from .papers.registry import REGISTRY, TRAJECTORIES

    parser = argparse.ArgumentParser(
        prog="python -m cbfkit",
        description="cbfkit: reproduce the experiments of cbfkit-book (CBF-QP, MPC-CBF).")
    parser.add_argument("--version", action="version", version=f"cbfkit {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the reproducible experiments")
    rep = sub.add_parser("reproduce", help="run one experiment and print its table rows",
                         description="Experiments: " + "; ".join(f"{k}: {v[1]}" for k, v in REGISTRY.items()))
    rep.add_argument("name", choices=sorted(REGISTRY), help="experiment name")
    rep.add_argument("--json", action="store_true", help="one JSON object per row (JSON lines)")
    rep.add_argument("--save-trajectories", metavar="DIR", default=None,
                     help="write one CSV per run into DIR (only " + ", ".join(sorted(TRAJECTORIES)) + ")")
    rep.add_argument("--force", action="store_true", help="overwrite existing files in DIR")
    cer = sub.add_parser("certify", help="randomized safety campaign of one controller",
                         description="Randomized safety campaign (cbfkit.certify): N scenarios, each "
                                     "a pure function of its seed, run with joblib or on a Dask cluster.")
    cer.add_argument("controller", choices=CONTROLLERS)
    cer.add_argument("--scenarios", type=_positive_int, required=True, metavar="N", help="number of scenarios")
    cer.add_argument("--seed", type=_seed, required=True, metavar="S", help="first seed (seeds S .. S+N-1)")
    cer.add_argument("--scheduler", type=_scheduler, default=None, metavar="ADDR",
                     help="Dask distributed scheduler address tcp://HOST:PORT (default: joblib processes)")
    cer.add_argument("--jobs", type=_positive_int, default=None, metavar="J",
                     help="joblib worker processes (default: all cores)")
    cer.add_argument("--json", action="store_true", help="one JSON object")
    claims.add_parser(sub)
    from . import grading                      # python -m cbfkit grade EXERCISE FILE (issue 23)
    grading.add_parser(sub)
    return parser


def _main(args) -> int:
    from .papers.registry import REGISTRY, TRAJECTORIES

    if args.command == "claims":
        from .papers import claims
        return claims.run(args)
    if args.command == "grade":                # the autograder prints its own one-line errors
        from . import grading
        from .papers.chapters.exercises import EXERCISES
        return grading.run(args, EXERCISES)
    if args.command == "list":
        _emit("".join(f"{k:16s} {desc}\n" for k, (_, desc) in sorted(REGISTRY.items())))
        return 0
    if args.command == "certify":
        from .certify import table_text

        res = run_isolated(_certify_job, args.controller, args.scenarios, args.seed, args.scheduler,
                           args.jobs or -1)
        _emit(json.dumps(res) + "\n" if args.json else table_text([res]))
        return 0
    tdir = None
    if args.save_trajectories is not None:
        if args.name not in TRAJECTORIES:
            raise _Failure(f"reproduce {args.name} writes no trajectories; --save-trajectories is only "
                           f"for {', '.join(sorted(TRAJECTORIES))}", EXIT_USAGE)
        from .papers.output import TrajectoryDir
        try:
            tdir = TrajectoryDir(args.save_trajectories, force=args.force)
        except CbfkitError as e:
            raise _Failure(str(e), EXIT_USAGE) from None
    elif args.force:
        raise _Failure("--force needs --save-trajectories", EXIT_USAGE)
    try:
        rows, files = run_isolated(_reproduce_job, args.name, tdir)
        if tdir is not None:
            tdir.files = dict(files)
            try:
                tdir.commit()
            except CbfkitError as e:
                raise _Failure(str(e), EXIT_USAGE) from None
            except OSError as e:
                raise _Failure(f"cannot write the trajectories: {_one_line(e)}") from None
    except BaseException:
        if tdir is not None:
            tdir.discard()
        raise
    _emit(_rows_text(rows, args.json))
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (see the module docstring)."""
    args = _parser().parse_args(argv)
    try:
        return _main(args)
    except _Failure as e:
        print(f"cbfkit: error: {e}", file=sys.stderr)
        return e.code
    except KeyboardInterrupt:
        print("cbfkit: interrupted", file=sys.stderr)
        return EXIT_INTERRUPT


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
