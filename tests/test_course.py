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
