"""Course scaffolding: objectives block per chapter, exercises with solutions, the instructor
page and the student build's configuration (no solutions)."""
import json
import re
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))
from student_config import student_config  # noqa: E402

CHAPTERS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))


def _markdown(nb_path):
    nb = json.loads(nb_path.read_text())
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown"]


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_chapter_opens_with_objectives_prerequisites_and_time(path):
    first = _markdown(path)[0]
    lines = first.split("\n")
    assert lines[0].startswith("# ")
    assert lines[2] == "```{admonition} Objectives, prerequisites and time", lines[:4]
    block = first.split("```{admonition}", 1)[1].split("\n```", 1)[0]
    for field in ("**Objectives.**", "**Prerequisites.**", "**Time.**"):
        assert field in block, (path.stem, field)
    assert re.search(r"\*\*Time\.\*\* About [0-9.]+ h", block), path.stem


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_chapter_has_four_exercises_one_of_them_coding_each_with_a_solution(path):
    text = "\n".join(_markdown(path))
    labels = re.findall(r"```\{exercise\}[^\n]*\n:label: (\S+)", text)
    solved = re.findall(r"```\{solution\} (\S+)", text)
    assert len(labels) >= 4, path.stem          # three on the chapter's ideas + one coding
    assert set(labels) <= set(solved), (path.stem, set(labels) - set(solved))
    # the coding exercise's solution is a module of tests/exercises/, checked by
    # tests/test_exercises.py
    assert "{literalinclude} ../tests/exercises/ch" in text, path.stem


def test_instructor_page_is_in_the_front_matter_and_covers_every_chapter():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    front = next(p for p in toc["parts"] if p["caption"] == "Front matter")
    assert {"file": "book/instructors"} in front["chapters"]
    page = (ROOT / "book" / "instructors.md").read_text()
    deps = [ln for ln in page.split("## Chapter dependencies", 1)[1].split("##", 1)[0].splitlines()
            if re.match(r"\| \d+ ", ln)]
    assert [int(ln.split()[1]) for ln in deps] == list(range(1, len(CHAPTERS) + 1))
    for heading in ("## A one-semester syllabus", "## Short-course paths", "## Software"):
        assert heading in page
    assert "make book-student" in page and "make book-student" in (ROOT / "Makefile").read_text()


def test_student_config_only_hides_solutions():
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    student = student_config(config)
    assert student["sphinx"]["config"]["hide_solutions"] is True
    assert "hide_solutions" not in config["sphinx"]["config"]           # the main build keeps them
    extra = ("hide_solutions", "html_copy_source", "html_theme_options")
    assert student["sphinx"]["config"]["html_copy_source"] is False     # no .ipynb with solutions
    assert {k: v for k, v in student["sphinx"]["config"].items() if k not in extra} \
        == config["sphinx"]["config"]
    assert not any(student["launch_buttons"].get(k) for k in ("binderhub_url", "colab_url"))
    same = lambda c: {k: v for k, v in c.items() if k not in ("sphinx", "title", "launch_buttons")}
    assert same(student) == same(config)
    assert student_config(config, "off")["execute"]["execute_notebooks"] == "off"
    with pytest.raises(ValueError, match="execute"):
        student_config(config, "sometimes")


def test_student_config_finds_the_local_extensions():
    """The student configuration is written to _build/, and Jupyter Book resolves
    ``local_extensions`` relative to the configuration file: relative paths broke
    ``make book-student`` ("Could not import extension mathjax_offline_svg")."""
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    ext = student_config(config)["sphinx"]["local_extensions"]
    assert ext and all(Path(p).is_absolute() and Path(p).is_dir() for p in ext.values()), ext


def _exercises(path):
    """``[(title, label), ...]`` of the {exercise} directives of a chapter notebook."""
    return re.findall(r"```\{exercise\}([^\n]*)\n:label: (\S+)", "\n".join(_markdown(path)))


def test_instructor_page_counts_are_the_books():
    """The exercise table of book/instructors.md: counts, coding exercise, starter and
    autograder checks of every chapter, computed here from the notebooks and the grader."""
    from cbfkit.papers.chapters.exercises import EXERCISES
    page = (ROOT / "book" / "instructors.md").read_text()
    section = page.split("\n## Exercises\n", 1)[1].split("\n## ", 1)[0]
    rows = [[c.strip() for c in ln.strip("|").split("|")] for ln in section.splitlines()
            if re.match(r"\| (\d+|all) \|", ln)]
    assert [r[0] for r in rows] == [str(int(p.stem[:2])) for p in CHAPTERS] + ["all"]
    total = coding_total = checks_total = points_total = 0
    for path, row in zip(CHAPTERS, rows):
        ex = _exercises(path)
        coding = [label for title, label in ex if "Coding" in title]
        grader = EXERCISES[f"ch{path.stem[:2]}"]
        assert row[1:3] == [str(len(ex)), str(len(coding))], (path.stem, row)
        assert row[3] == f"{{numref}}`{coding[0]}`", (path.stem, row)
        assert row[4] == f"`exercises/{grader.solution}.py`" and (ROOT / "exercises" / f"{grader.solution}.py").is_file()
        assert row[5] == f"{len(grader.checks)} checks, {grader.max_score:g} points", (path.stem, row)
        total += len(ex)
        coding_total += len(coding)
        checks_total += len(grader.checks)
        points_total += grader.max_score
    assert rows[-1][1:3] == [str(total), str(coding_total)]
    assert rows[-1][5] == f"{checks_total} checks, {points_total:g} points"


def test_instructor_page_assigns_every_exercise_and_cites_only_real_ones():
    page = (ROOT / "book" / "instructors.md").read_text()
    book = {label for p in CHAPTERS for _, label in _exercises(p)}
    cited = set(re.findall(r"\{numref\}`([^`]+)`", page))
    assert cited <= book, cited - book
    plan = page.split("## A one-semester syllabus", 1)[1].split("## Midterm", 1)[0]
    assigned = set(re.findall(r"\{numref\}`([^`]+)`", plan))
    assert assigned == book, book - assigned                     # all 40, in a week or a problem set
    assert "**Problem set 1**" in plan and "**Problem set 2**" in plan and "| Criterion | Weight |" in plan
    weights = re.findall(r"^\| [^|]+ \| (\d+) % \|", plan.split("## Assessment plan", 1)[1], re.M)
    assert sum(map(int, weights[:5])) == 100                      # the assessment parts
    midterm = page.split("## Midterm (chapters 1-5)", 1)[1].split("\n## ", 1)[0]
    questions = re.findall(r"```\{exercise\}\n:label: (\S+)\n\n\*\*\(Chapters? ([\d-]+)\.\)\*\*", midterm)
    assert len(questions) >= 4 and all(int(ch.split("-")[-1]) <= 5 for _, ch in questions)
    assert {q for q, _ in questions} == set(re.findall(r"```\{solution\} (\S+)", midterm))


def test_the_student_edition_replaces_the_instructor_page(tmp_path):
    import stage_book
    executed = ROOT / "notebooks"                   # the stored outputs stand in for executed copies
    stage_book.stage(tmp_path / "s", ROOT / "_config.yml", executed, student=True)
    page = (tmp_path / "s" / "book" / "instructors.md").read_text()
    assert page == stage_book.STUDENT_INSTRUCTORS and "{solution}" not in page and "{exercise}" not in page
    assert "--student" in (ROOT / "Makefile").read_text().split("book-student:", 1)[1].split("\n\n", 1)[0]
