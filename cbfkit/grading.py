"""Autograder for the book's coding exercises: ``python -m cbfkit grade EXERCISE FILE``.

A student's file (a Python module defining the exercise's functions, as in its starter file
``exercises/chNN_*.py``) is imported and run through the exercise's checks, the same checks
``tests/test_exercises.py`` runs on the reference solutions. Each check has points; a check
scores its points when it passes and 0 otherwise, with the one message a student needs (what
was expected, for which input, what came back). The report is text for the student, or
Gradescope's ``results.json`` (``--results FILE``), which Gradescope, Otter-Grader and LMSs
that take Gradescope's format read.

    python -m cbfkit grade ch01 my_two_rows.py
    python -m cbfkit grade ch05 solution.py --results results.json
    python -m cbfkit grade --list

The exercises and their checks are the book's (:mod:`cbfkit.papers.chapters.exercises`, handed
in by the CLI: the library does not import the reproduction layer); this module only loads,
runs, scores and reports. Exit status: 0 full marks, 1 a check lost points,
2 a usage error (unknown exercise, missing file), one line each, never a traceback.
"""
from __future__ import annotations

import importlib.util
import json
import signal
import sys
import traceback
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Callable

CHECK_SECONDS = 60          # a check that runs longer scores 0 ("took longer than 60 s")


@dataclass(frozen=True)
class Check:
    """One graded property of a student's module.

    ``run(module)`` returns nothing when the property holds and raises ``AssertionError``
    with the message for the student when it does not.
    """

    name: str
    points: float
    run: Callable[[ModuleType], None]


@dataclass(frozen=True)
class Exercise:
    """A coding exercise: its chapter, the functions the student writes and its checks."""

    key: str                    # "ch01"
    number: str                 # "1.4": the exercise's number in the book
    title: str                  # "Exercise 1.4 (the two-row filter by active sets)"
    functions: tuple[str, ...]  # names the student's module must define
    checks: tuple[Check, ...]
    solution: str               # the reference solution's module name in tests/exercises/

    @property
    def max_score(self) -> float:
        return float(sum(c.points for c in self.checks))


@dataclass(frozen=True)
class CheckResult:
    name: str
    score: float
    max_score: float
    message: str = ""


@dataclass(frozen=True)
class Report:
    exercise: str
    title: str
    file: str
    results: tuple[CheckResult, ...] = field(default_factory=tuple)

    @property
    def score(self) -> float:
        return float(sum(r.score for r in self.results))

    @property
    def max_score(self) -> float:
        return float(sum(r.max_score for r in self.results))

    def text(self) -> str:
        lines = [f"{self.title}: {self.file}"]
        for r in self.results:
            mark = "pass" if r.score == r.max_score else "FAIL"
            lines.append(f"  [{mark}] {r.score:g}/{r.max_score:g}  {r.name}")
            if r.message:
                lines.append(f"         {r.message}")
        lines.append(f"score: {self.score:g}/{self.max_score:g}")
        return "\n".join(lines) + "\n"

    def gradescope(self) -> dict:
        """Gradescope's autograder ``results.json`` (also read by Otter-Grader)."""
        return {"score": self.score, "max_score": self.max_score, "visibility": "visible",
                "stdout_visibility": "visible",
                "output": f"{self.title}: {self.score:g}/{self.max_score:g}",
                "tests": [{"name": r.name, "score": r.score, "max_score": r.max_score,
                           "output": r.message or "passed", "visibility": "visible",
                           "status": "passed" if r.score == r.max_score else "failed"}
                          for r in self.results]}


class GradingError(Exception):
    """A usage error of the grader (unknown exercise, unreadable file): one line for the user."""


def load(path: str | Path) -> ModuleType:
    """Import the student's file as a fresh module (not cached in ``sys.modules``).

    Raises ``GradingError`` when the file is missing; an exception while importing it is
    raised as is (:func:`grade` turns it into a zero score with its message)."""
    path = Path(path)
    if not path.is_file():
        raise GradingError(f"{path}: no such file")
    name = f"cbfkit_student_{uuid.uuid4().hex}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise GradingError(f"{path}: not a Python file")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _one_line(e: BaseException, path: Path | None = None) -> str:
    """``e`` as one line, with the student's file line where it was raised."""
    where = ""
    if path is not None:
        frames = [f for f in traceback.extract_tb(e.__traceback__) if Path(f.filename) == path.resolve()
                  or f.filename == str(path)]
        if frames:
            where = f" (line {frames[-1].lineno} of {path.name})"
    msg = str(e).strip().splitlines()[0] if str(e).strip() else ""
    if isinstance(e, AssertionError):
        return (msg or "a check failed") + where
    if isinstance(e, NotImplementedError):
        return f"not implemented yet: {msg}" if msg else "not implemented yet"
    return f"raised {type(e).__name__}{': ' + msg if msg else ''}{where}"


class _Timeout(Exception):
    pass


def _run_with_limit(fn: Callable[[], None], seconds: int) -> None:
    if not hasattr(signal, "SIGALRM"):          # Windows: no time limit
        fn()
        return

    def alarm(*_):
        raise _Timeout(f"took longer than {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        fn()
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def grade(exercise: Exercise, path: str | Path, seconds: int = CHECK_SECONDS) -> Report:
    """Run every check of ``exercise`` on the student's file ``path``."""
    path = Path(path)
    title = exercise.title
    try:
        module = load(path)
    except GradingError:
        raise
    except BaseException as e:                       # noqa: BLE001  (a student's file may raise anything)
        if isinstance(e, KeyboardInterrupt):
            raise
        msg = f"the file does not import: {_one_line(e, path)}"
        if isinstance(e, SyntaxError):
            msg = f"the file does not import: SyntaxError at line {e.lineno}: {e.msg}"
        return Report(exercise.key, title, str(path),
                      tuple(CheckResult(c.name, 0.0, float(c.points), msg) for c in exercise.checks))
    missing = [f for f in exercise.functions if not callable(getattr(module, f, None))]
    results = []
    for check in exercise.checks:
        if missing:
            results.append(CheckResult(check.name, 0.0, float(check.points),
                                       f"the file defines no function {', '.join(missing)}"))
            continue
        try:
            _run_with_limit(lambda: check.run(module), seconds)
        except KeyboardInterrupt:
            raise
        except BaseException as e:                   # noqa: BLE001
            results.append(CheckResult(check.name, 0.0, float(check.points), _one_line(e, path)))
        else:
            results.append(CheckResult(check.name, float(check.points), float(check.points)))
    return Report(exercise.key, title, str(path), tuple(results))


def find(key: str, exercises: dict[str, Exercise]) -> Exercise:
    """The exercise named ``key``: "ch01", "1", "01", "1.4" or its solution's module "ch01_two_rows"."""
    k = key.strip().lower().removesuffix(".py")
    for ex in exercises.values():
        chapter = int(ex.key[2:])
        if k in (ex.key, ex.number, ex.solution, str(chapter), f"{chapter:02d}", f"ch{chapter}"):
            return ex
    raise GradingError(f"unknown exercise {key!r}; one of {', '.join(sorted(exercises))} "
                       f"(python -m cbfkit grade --list)")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("grade", help="grade a coding exercise (autograder)",
                              description="Grade a student's solution of a coding exercise with the "
                                          "checks the book's tests run on the reference solution.")
    p.add_argument("exercise", nargs="?", help="ch01 ... ch10 (or the chapter number)")
    p.add_argument("file", nargs="?", help="the student's Python file")
    p.add_argument("--list", action="store_true", help="list the exercises and their checks")
    p.add_argument("--results", metavar="JSON", default=None,
                   help="also write Gradescope's results.json (Otter-Grader reads it too) here")
    p.add_argument("--json", action="store_true", help="print the results.json instead of the text report")


def run(args, exercises: dict[str, Exercise]) -> int:
    """The ``grade`` command over ``exercises`` (the CLI passes the book's,
    :data:`cbfkit.papers.chapters.exercises.EXERCISES`); returns the exit status and prints
    one line on a usage error."""
    try:
        if args.list:
            for ex in exercises.values():
                print(f"{ex.key}  {ex.title}  ({len(ex.checks)} checks, {ex.max_score:g} points; "
                      f"functions: {', '.join(ex.functions)})")
            return 0
        if not args.exercise or not args.file:
            raise GradingError("usage: python -m cbfkit grade EXERCISE FILE (or --list)")
        report = grade(find(args.exercise, exercises), args.file)
        if args.results:
            try:
                Path(args.results).write_text(json.dumps(report.gradescope(), indent=1) + "\n")
            except OSError as e:
                raise GradingError(f"cannot write {args.results}: {e.strerror or e}") from None
    except GradingError as e:
        print(f"cbfkit: error: {e}", file=sys.stderr)
        return 2
    sys.stdout.write(json.dumps(report.gradescope(), indent=1) + "\n" if args.json else report.text())
    return 0 if report.score == report.max_score else 1
