"""Lay out the book's sources with the executed notebooks, for a build that executes nothing.

``make book`` first brings every ``_build/executed/notebooks/NAME.ipynb`` up to date: written
by the nbval run of ``make test`` (``notebooks/conftest.py``), or executed by ``make`` itself
when missing or older than one of the notebook's inputs. This script then copies the
repository's top-level sources (``_config.yml``, ``_toc.yml``, ``book/``, ...; not ``_build``,
``.venv`` or dot-files) to ``OUT``, puts the executed notebooks in ``OUT/notebooks`` and
writes ``OUT/_config.yml`` from ``--config`` (default ``_config.yml``) with
``execute.execute_notebooks: off``, so that Jupyter Book renders those outputs as they are.
With ``--student`` the instructors' page (syllabus, midterm and its solutions) is replaced by a
note.

The online path is built from ``repository.url`` alone (:func:`repository_settings`): with a
repository named, the Binder and Colab launch buttons and the repository button are turned
on; with none (``url: ""``, the default), they are off, the Colab install cells are dropped
from the staged notebooks, and the script prints how to enable them. The built site then
links no repository that the configuration does not name (checked on the built HTML by
``scripts/check_site.py``).

    .venv/bin/python scripts/stage_book.py OUT [--config CONFIG] [--executed DIR]
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SKIP = {"_build", "notebooks"}
BINDER = "https://mybinder.org"
COLAB = "https://colab.research.google.com"
ENABLE = ("no repository named in _config.yml: no launch buttons, repository button or Colab "
          "cells; to enable them set repository.url (https://github.com/OWNER/REPO) and run make colab-cells")


def configured_repository(cfg: dict) -> str:
    """The repository URL the configuration names (``repository.url``), ``""`` for none."""
    return str((cfg.get("repository") or {}).get("url") or "").strip().rstrip("/")


def repository_settings(cfg: dict) -> dict:
    """``cfg`` with the launch buttons and the repository button on exactly when it names a
    repository (any other launch option, e.g. ``notebook_interface``, is kept)."""
    url = configured_repository(cfg)
    out = dict(cfg)
    out["repository"] = {**(cfg.get("repository") or {}), "url": url}
    out["launch_buttons"] = {**(cfg.get("launch_buttons") or {}),
                             "binderhub_url": BINDER if url else "", "colab_url": COLAB if url else ""}
    out["html"] = {**(cfg.get("html") or {}), "use_repository_button": bool(url)}
    return out


def without_colab_cells(nb: dict) -> dict:
    """Notebook ``nb`` without its Colab install cell (tag ``colab-setup``)."""
    if "cells" not in nb:
        return nb
    cells = [c for c in nb["cells"] if "colab-setup" not in c.get("metadata", {}).get("tags", [])]
    return {**nb, "cells": cells}


STUDENT_INSTRUCTORS = """# For instructors

This is the student edition. The course kit (weekly plan, assessment plan, midterm and its
solutions) is in the instructor edition of the book (`make book`, `make pdf`).
"""


def stage(out: Path, config: Path, executed: Path, student: bool = False) -> list[str]:
    """Write the staged sources to ``out``; return the names of the notebooks placed there.

    Raises ``FileNotFoundError`` naming the notebooks of ``notebooks/`` that ``executed``
    lacks (``make book`` executes them first).
    """
    notebooks = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
    missing = [n for n in notebooks if not (executed / n).is_file()]
    if missing:
        raise FileNotFoundError(f"not executed (in {executed}): {', '.join(missing)}")
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    for p in sorted(ROOT.iterdir()):
        if p.name.startswith(".") or p.name in SKIP:
            continue
        if p.is_dir():
            shutil.copytree(p, out / p.name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(p, out / p.name)
    shutil.copytree(ROOT / "notebooks", out / "notebooks",
                    ignore=shutil.ignore_patterns("*.ipynb", "__pycache__", ".ipynb_checkpoints"))
    cfg = repository_settings(yaml.safe_load(config.read_text()))
    for n in notebooks:
        nb = None if configured_repository(cfg) else json.loads((executed / n).read_text(encoding="utf-8"))
        if nb is None or without_colab_cells(nb) == nb:
            shutil.copy2(executed / n, out / "notebooks" / n)
        else:
            (out / "notebooks" / n).write_text(json.dumps(without_colab_cells(nb), indent=1, ensure_ascii=False)
                                               + "\n", encoding="utf-8")
    cfg["execute"] = {**(cfg.get("execute") or {}), "execute_notebooks": "off"}
    (out / "_config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    if student:                      # students see neither the midterm nor its solutions
        (out / "book" / "instructors.md").write_text(STUDENT_INSTRUCTORS)
    return notebooks


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--config", type=Path, default=ROOT / "_config.yml")
    ap.add_argument("--executed", type=Path, default=ROOT / "_build" / "executed" / "notebooks")
    ap.add_argument("--student", action="store_true",
                    help="the student edition: book/instructors.md becomes a one-paragraph note")
    args = ap.parse_args(argv)
    try:
        names = stage(args.out.resolve(), args.config, args.executed, args.student)
    except FileNotFoundError as e:
        print(f"stage_book: {e}", file=sys.stderr)
        return 2
    print(f"staged {len(names)} executed notebooks in {args.out}")
    if not configured_repository(yaml.safe_load(args.config.read_text())):
        print(f"stage_book: {ENABLE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
