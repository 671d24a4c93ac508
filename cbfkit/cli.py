"""Command line.

``python -m cbfkit reproduce NAME [--json] [--save-trajectories DIR] [--force]`` runs one
experiment; ``python -m cbfkit certify CONTROLLER --scenarios N --seed S [--scheduler ADDR]
[--json]`` runs the randomized safety campaign of :mod:`cbfkit.certify`.

Failures are one line on stderr: exit code 2 for a user error (bad argument, unusable output
folder, existing file without ``--force``, a Dask scheduler that cannot be reached within
:data:`SCHEDULER_TIMEOUT`), 1 for a failure during the run (solver error, file system error,
output not writable: a full disk, a closed stdout, a file size limit; the partial output is
then removed from a regular file), 130 when interrupted (Ctrl-C), 143 when terminated (SIGTERM
to the command's process: its computing child is stopped and staged files are discarded, as
for Ctrl-C). A command that needs an optional dependency which is not installed fails with
exit code 1 and one line naming the extra of ``cbfkit-book`` to install
(:class:`~cbfkit.errors.MissingExtraError`). ``certify --scenarios`` is at
most :data:`MAX_SCENARIOS`; ``--scheduler`` is a ``tcp://HOST[:PORT]`` address (``tls://`` needs
a security configuration that the command line does not take: pass a ``distributed.Client`` to
:func:`cbfkit.certify.run_campaign` instead). The output folder is checked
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
import contextlib
import io
import json
import multiprocessing as mp
import os
import signal
import stat
import sys

from . import __version__, tables
from .errors import CbfkitError, MissingExtraError
from ._optional import require

EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPT, EXIT_TERMINATED = 1, 2, 130, 143
#: the largest ``certify --scenarios`` (a campaign of 10^6 scenarios runs for hours; more is a typo)
MAX_SCENARIOS = 1_000_000
#: seconds ``certify --scheduler`` waits for the scheduler before failing with exit code 2
SCHEDULER_TIMEOUT = 10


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


class _Terminated(BaseException):
    """SIGTERM received by the parent (``kill PID``, a batch system): handled like Ctrl-C."""


def _on_sigterm(signum, frame):
    raise _Terminated()


class _UsageError(Exception):
    """Raised in the child for a user error found only there (an unreachable scheduler): the
    parent exits with :data:`EXIT_USAGE`."""


def _one_line(e: BaseException) -> str:
    msg = " ".join(str(e).split())
    return msg if isinstance(e, CbfkitError) else f"{type(e).__name__}: {msg}"


#: seconds the parent waits for the child to exit once its result has arrived, before
#: terminating it (the child has nothing left to do then but end its worker processes)
CHILD_EXIT_GRACE = 2.0


def _end_worker_pools() -> None:
    """Shut down joblib's reusable loky executor, if this process started one.

    Its idle workers are kept alive for reuse (for 300 s); a forked ``multiprocessing`` child
    joins its non-daemon children when it exits, so a child that ran a joblib campaign would
    wait for them (reliability audit 3, finding 1: ``certify`` hung after its work in 4 of 8
    runs)."""
    mod = sys.modules.get("joblib.externals.loky.reusable_executor")
    executor = getattr(mod, "_executor", None)
    if executor is not None:
        try:   # joblib's MemmappingExecutor.terminate also removes its temporary folder
            getattr(executor, "terminate", executor.shutdown)(kill_workers=True)
        except Exception:      # noqa: BLE001 - the child exits with os._exit right after
            pass


def _child_terminated(signum, frame) -> None:
    """SIGTERM in the child (the parent's :func:`_stop`): end the worker pools the job started
    (their semaphores and memmapping folders removed, not left to loky's resource tracker,
    which prints a "leaked objects" warning for each), then leave at once."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _end_worker_pools()
    _run_finalizers()
    os._exit(EXIT_TERMINATED)


def _run_finalizers() -> None:
    """The finalizers ``multiprocessing``'s exit handler runs (semaphores unlinked), not its join."""
    try:
        from multiprocessing import util as mp_util

        mp_util._run_finalizers(0)
        mp_util._run_finalizers()
    except Exception:      # noqa: BLE001
        pass


def _child(conn, job, args) -> None:
    """Run ``job(*args)`` in the child; send ``("ok", result)`` or ``("error", message)``, end
    the worker pools the job started, and leave with ``os._exit`` (no exit handlers: the
    result is out, and ``multiprocessing``'s handler would join worker processes)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # the parent handles Ctrl-C
    signal.signal(signal.SIGTERM, _child_terminated)  # the parent's _stop ends the child
    try:   # a process group of its own: the parent's _stop ends it with every worker it started
        os.setpgid(0, 0)
    except OSError:
        pass
    code = 0
    try:
        try:
            out = ("ok", job(*args))
        except _UsageError as e:
            out = ("usage", _one_line(e.__cause__ or e) if not str(e) else str(e))
        except BaseException as e:                         # noqa: BLE001 - reported as one line
            out = ("error", _one_line(e))
        try:
            conn.send(out)
        except BaseException:                              # noqa: BLE001 - the parent sees EOF
            code = 1
        finally:
            conn.close()
        _end_worker_pools()
        _run_finalizers()
        for stream in (sys.stdout, sys.stderr):
            try:
                if stream is not None:
                    stream.flush()
            except (OSError, ValueError):
                pass
    finally:
        os._exit(code)


def run_isolated(job, *args):
    """``job(*args)`` in a forked child process (see the module docstring).

    Returns the job's result as soon as it has arrived and the child has exited, or
    :data:`CHILD_EXIT_GRACE` seconds later (the child is then terminated); raises
    :class:`_Failure` if it raised or died, and lets the parent's ``KeyboardInterrupt``
    through after terminating the child.
    """
    ctx = mp.get_context("fork")
    reader, writer = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(writer, job, args), daemon=False)
    proc.start()
    try:   # also here (the child does the same): no race with a Ctrl-C right after the fork
        os.setpgid(proc.pid, proc.pid)
        proc.cbfkit_group = True
    except OSError:
        proc.cbfkit_group = os.getpgid(proc.pid) == proc.pid if proc.is_alive() else False
    writer.close()
    try:
        try:
            status, value = reader.recv()
        except EOFError:
            proc.join()
            raise _Failure(f"the computation died (exit code {proc.exitcode})") from None
        proc.join(CHILD_EXIT_GRACE)
        if proc.is_alive():                # the result is in: do not wait for the child's exit
            _stop(proc)
    except BaseException:
        try:                                           # a second Ctrl-C must not break cleanup
            previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
        except ValueError:                             # not the main thread: no handler to set
            previous = None
        try:
            _stop(proc)
        finally:   # restored: main() may run in a longer-lived process (tests, a notebook)
            if previous is not None:
                signal.signal(signal.SIGINT, previous)
        raise
    finally:
        reader.close()
    if status != "ok":
        raise _Failure(value, EXIT_USAGE if status == "usage" else EXIT_FAILURE)
    return value


def _stop(proc) -> None:
    """Terminate ``proc`` and its process group (SIGTERM, then SIGKILL after 5 s) if it is still
    alive, and reap it. The child leads its own group (:func:`_child`), so the joblib workers it
    started end with it (before, after a Ctrl-C they were left idle, owned by init, for minutes)."""
    if proc.is_alive():
        proc.terminate()                      # the child ends its pools first (_child_terminated)
        proc.join(5.0)
        if proc.is_alive():
            _signal_group(proc, signal.SIGKILL)
            proc.join()
    _signal_group(proc, signal.SIGTERM)       # whatever the child left in its group


def _signal_group(proc, sig) -> None:
    """``sig`` to the process group ``proc`` leads (or to ``proc`` alone, if it does not lead one)."""
    if getattr(proc, "cbfkit_group", False) and proc.pid != os.getpgrp():
        try:
            os.killpg(proc.pid, sig)
        except (ProcessLookupError, PermissionError, OSError):
            pass
        return
    if proc.is_alive():
        try:
            os.kill(proc.pid, sig)
        except (ProcessLookupError, OSError):
            pass


def _reproduce_job(name: str, tdir):
    from .papers.registry import get

    rows = get(name)(save_trajectories=tdir)
    return rows, ({} if tdir is None else tdir.files)


def _certify_job(controller: str, n: int, seed: int, scheduler: str | None, jobs: int):
    from .certify import run_campaign

    if scheduler is None:
        return run_campaign(controller, n, seed, n_jobs=jobs).as_dict()
    Client = require("distributed", "certify", "certify --scheduler").Client

    try:         # connecting is the user's address at stake: exit code 2 if it fails
        client = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
    except (OSError, TimeoutError, ValueError, TypeError) as e:
        raise _UsageError(f"--scheduler {scheduler}: cannot connect to a Dask scheduler there within "
                          f"{SCHEDULER_TIMEOUT} s ({_one_line(e)})") from None
    try:
        return run_campaign(controller, n, seed, scheduler=client).as_dict()
    finally:
        client.close()


def _emit(text: str) -> None:
    """Write ``text`` to stdout; a failed write (full disk, closed pipe or stdout, a file size
    limit) is a failure, and a regular file gets back the size it had before (no truncated
    output is left).

    The bytes go to the file descriptor with ``os.write`` until all are written: the text
    layer's buffered write drops the error of a short write (``ulimit -f``: 1024 bytes written,
    exit code 0). A stdout without a descriptor (a test's capture) is written as text."""
    out = sys.stdout
    if out is None:
        raise _Failure("cannot write the output: stdout is closed")
    try:
        fd = out.fileno()
    except (OSError, ValueError, io.UnsupportedOperation, AttributeError):
        fd = None
    if fd is None:
        try:
            out.write(text)
            out.flush()
        except OSError as e:
            raise _Failure(f"cannot write the output to stdout ({e.strerror or type(e).__name__})") from None
        return
    encoding = getattr(out, "encoding", None) or "utf-8"
    try:
        data = text.encode(encoding, getattr(out, "errors", None) or "strict")
    except UnicodeEncodeError as e:
        raise _Failure(f"cannot write the output in stdout's encoding {encoding} ({e.reason} at character "
                       f"{text[e.start]!r}); set PYTHONIOENCODING=utf-8") from None
    start = None
    try:
        out.flush()
        if stat.S_ISREG(os.fstat(fd).st_mode):
            start = os.fstat(fd).st_size if _appending(fd) else os.lseek(fd, 0, os.SEEK_CUR)
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
    except OSError as e:
        try:   # remove the partial output, and keep the interpreter's final flush quiet
            if start is not None:
                os.ftruncate(fd, start)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, fd)
            os.close(devnull)
        except (OSError, ValueError):
            pass
        raise _Failure(f"cannot write the output to stdout ({e.strerror or type(e).__name__})") from None


def _appending(fd: int) -> bool:
    """True if ``fd`` was opened with O_APPEND (``>>``)."""
    import fcntl

    return bool(fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_APPEND)


def _rows_text(rows: list[dict], as_json: bool) -> str:
    buf = io.StringIO()
    if as_json:
        for r in rows:
            buf.write(json.dumps(r, default=_json_default) + "\n")
    else:
        print(tables.text(rows), file=buf)
    return buf.getvalue()


def _int_at_least(lo: int, hi: int | None = None, cap: str = ""):
    """An argparse type: an integer >= ``lo`` (and <= ``hi``; ``cap`` names that limit), one line
    from argparse otherwise."""
    def parse(s: str) -> int:
        try:
            v = int(s)
        except ValueError:
            v = None
        if v is None or v < lo or (hi is not None and v > hi):
            want = f">= {lo}" if hi is None else f"in [{lo}, {hi}]{cap}"
            raise argparse.ArgumentTypeError(f"must be an integer {want}, got {s!r}")
        return v
    return parse


_positive_int, _seed = _int_at_least(1), _int_at_least(0)
_scenarios = _int_at_least(1, MAX_SCENARIOS, " (cbfkit.cli.MAX_SCENARIOS)")


def _scheduler(s: str) -> str:
    """An argparse type: a Dask scheduler address ``tcp://HOST[:PORT]``."""
    from urllib.parse import urlsplit

    if s.startswith("tls://"):
        raise argparse.ArgumentTypeError(
            f"tls:// schedulers need a security configuration that the command line does not take; "
            f"give a tcp://HOST:PORT address, or pass a distributed.Client to cbfkit.certify.run_campaign "
            f"(got {s!r})")
    try:
        parts = urlsplit(s)
        ok = parts.scheme == "tcp" and bool(parts.hostname) and parts.port is not None and 0 < parts.port < 65536 \
            and parts.path in ("", "/") and not parts.query and not parts.fragment
    except ValueError:
        ok = False
    if not ok:
        raise argparse.ArgumentTypeError(f"must be a Dask scheduler address tcp://HOST:PORT, got {s!r}")
    return s


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``prog: error: ...``, exit code 2), without
    the usage block that argparse prints first (``--help`` shows it)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {' '.join(message.split())} (--help for usage)\n")


def _parser() -> argparse.ArgumentParser:
    from .certify import CONTROLLERS, PHYSICS_CONTROLLERS
    from .papers import claims
    from .papers.registry import REGISTRY, TRAJECTORIES

    parser = _Parser(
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
    cer.add_argument("controller", choices=CONTROLLERS + PHYSICS_CONTROLLERS)
    cer.add_argument("--scenarios", type=_scenarios, required=True, metavar="N",
                     help=f"number of scenarios (1 .. {MAX_SCENARIOS})")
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
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):        # its text goes out through _emit
            code = claims.run(args)
        _emit(buf.getvalue())
        return code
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
    import threading

    main_thread = threading.current_thread() is threading.main_thread()
    # before parsing (building the parser imports the registry): a SIGTERM is one line from here on
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if main_thread else None
    try:
        args = _parser().parse_args(argv)
        return _main(args)
    except _Failure as e:
        print(f"cbfkit: error: {e}", file=sys.stderr)
        return e.code
    except MissingExtraError as e:               # a command run in this process (claims, grade)
        print(f"cbfkit: error: {_one_line(e)}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        print("cbfkit: interrupted", file=sys.stderr)
        return EXIT_INTERRUPT
    except _Terminated:
        print("cbfkit: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
