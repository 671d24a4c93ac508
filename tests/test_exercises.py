"""The coding exercises (``tests/exercises/``, one reference solution per chapter) and their autograder.

Each reference solution is graded by ``cbfkit.grading`` with the exercise's checks
(``cbfkit/papers/chapters/exercises.py``: against the package function that does the same job
and against an independent computation: a closed form, a brute-force search or a finite
difference) and must get full marks, so a wrong solution, or a package function that drifts
from the exercise, fails here. A broken solution gets a partial score with messages that say
what is wrong; a starter file (``exercises/``) gets 0 and "not implemented yet".
"""
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from cbfkit import grading
from cbfkit.papers.chapters.exercises import EXERCISES

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
SOLUTIONS = sorted(p.name for p in (ROOT / "tests" / "exercises").glob("ch[0-9][0-9]_*.py"))
sys.path.insert(0, str(ROOT / "scripts"))
import make_starters  # noqa: E402


@pytest.mark.parametrize("key", sorted(EXERCISES))
def test_every_reference_solution_gets_full_marks(key):
    ex = EXERCISES[key]
    report = grading.grade(ex, ROOT / "tests" / "exercises" / f"{ex.solution}.py")
    assert report.score == report.max_score == 10, report.text()
    assert all(r.message == "" for r in report.results)
    assert len(ex.checks) >= 2                                  # partial credit is possible


def _broken(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_broken_solution_gets_a_partial_score_and_says_what_is_wrong(tmp_path):
    # chapter 1 without the both-active case: right whenever at most one row is active
    src = (ROOT / "tests" / "exercises" / "ch01_two_rows.py").read_text()
    broken = src.replace("candidates.append(u_ref + A.T @ lam)", "pass")
    assert broken != src
    report = grading.grade(EXERCISES["ch01"], _broken(tmp_path, "two_rows.py", broken))
    by_name = {r.name: r for r in report.results}
    assert 0 < report.score < report.max_score, report.text()
    failed = [r for r in report.results if r.score < r.max_score]
    assert [r.name for r in failed] == ["both rows active: matches cbfkit.qp.cbf_qp",
                                        "the returned input satisfies both rows"], report.text()
    assert "both rows active: solve A u = b" in failed[0].message and "expected [" in failed[0].message
    assert "returned None for a feasible pair" in failed[1].message
    assert by_name["infeasible rows give None"].score == 2 and report.score == 5
    # chapter 9 with the settling band read as 5 %: rise time right, settling wrong
    src9 = (ROOT / "tests" / "exercises" / "ch09_step.py").read_text()
    report = grading.grade(EXERCISES["ch09"], _broken(tmp_path, "step.py", src9.replace("band=0.02", "band=0.05")))
    scores = [r.score for r in report.results]
    assert scores[0] == 3 and scores[1] == 0 and 0 < report.score < 10, report.text()
    assert "settling time (2 % band)" in report.results[1].message


def test_the_grader_reports_a_file_that_does_not_import_or_lacks_the_function(tmp_path):
    ex = EXERCISES["ch07"]
    bad = grading.grade(ex, _broken(tmp_path, "syntax.py", "def unicycle_inputs(:\n"))
    assert bad.score == 0 and "SyntaxError at line 1" in bad.results[0].message
    none = grading.grade(ex, _broken(tmp_path, "empty.py", "x = 1\n"))
    assert none.score == 0 and "defines no function unicycle_inputs, largest_point_speed" in none.results[0].message
    boom = grading.grade(ex, _broken(tmp_path, "boom.py", "def unicycle_inputs(t, a, u):\n    return 1 / 0\n"
                                                         "def largest_point_speed(*a):\n    return 0.0\n"))
    assert boom.score == 0 and "raised ZeroDivisionError: division by zero (line 2 of boom.py)" in boom.results[0].message


def test_gradescope_results_and_the_command_line(tmp_path):
    ref = ROOT / "tests" / "exercises" / "ch04_braking.py"
    out = tmp_path / "results.json"
    run = subprocess.run([sys.executable, "-m", "cbfkit", "grade", "4", str(ref), "--results", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 0 and run.stdout.strip().endswith("score: 10/10"), run.stdout + run.stderr
    res = json.loads(out.read_text())
    assert res["score"] == res["max_score"] == 10 and len(res["tests"]) == len(EXERCISES["ch04"].checks)
    assert all({"name", "score", "max_score", "output"} <= set(t) for t in res["tests"])
    starter = ROOT / "exercises" / "ch04_braking.py"
    run = subprocess.run([sys.executable, "-m", "cbfkit", "grade", "ch04", str(starter)], capture_output=True, text=True)
    assert run.returncode == 1 and "score: 0/10" in run.stdout and "not implemented yet" in run.stdout
    for argv, needle in ((["ch99", str(ref)], "unknown exercise 'ch99'"),
                         (["ch04", str(tmp_path / "nope.py")], "no such file"),
                         (["ch04"], "usage: python -m cbfkit grade EXERCISE FILE"),
                         (["ch04", str(ref), "--results", str(tmp_path / "no" / "dir.json")], "cannot write")):
        run = subprocess.run([sys.executable, "-m", "cbfkit", "grade", *argv], capture_output=True, text=True)
        assert run.returncode == 2 and run.stderr.count("\n") == 1 and needle in run.stderr, (argv, run.stderr)
        assert "Traceback" not in run.stderr


def test_every_coding_exercise_has_a_current_starter_file_that_scores_zero():
    assert make_starters.main(["--check"]) == 0, "run scripts/make_starters.py"
    for key, ex in EXERCISES.items():
        report = grading.grade(ex, ROOT / "exercises" / f"{ex.solution}.py")
        assert report.score == 0 and all("not implemented yet" in r.message for r in report.results), key


def test_the_exercise_numbers_are_the_books():
    """Exercise N.4 of chapter N is its coding exercise (the fourth {exercise} of the notebook)."""
    for nb in CHAPTERS:
        ex = EXERCISES[f"ch{nb.stem[:2]}"]
        labels = re.findall(r"```\{exercise\}([^\n]*)\n:label: (\S+)", _markdown(nb))
        k = int(ex.number.split(".")[1])
        assert "Coding" in labels[k - 1][0] and "-code-" in labels[k - 1][1], (nb.stem, labels)
        assert ex.number == f"{int(nb.stem[:2])}.{k}"


def _markdown(path):
    return "\n".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"]
                     if c["cell_type"] == "markdown")


def test_every_chapter_has_a_coding_exercise_whose_solution_is_tested_here():
    assert len(SOLUTIONS) == len(CHAPTERS)
    for nb, module in zip(CHAPTERS, SOLUTIONS):
        assert module[2:4] == nb.stem[:2], (nb.stem, module)
        text = _markdown(nb)
        exercises = set(re.findall(r"```\{exercise\}[^\n]*\n:label: (\S+)", text))
        blocks = re.findall(r"```\{solution\} (\S+)\n(.*?)\n```\n", text, re.S)
        shown = [label for label, body in blocks
                 if f"{{literalinclude}} ../tests/exercises/{module}" in body]
        assert shown and set(shown) <= exercises, f"{nb.stem}: no solution shows {module}"
        assert EXERCISES[f"ch{module[2:4]}"].solution == module[:-3], module
