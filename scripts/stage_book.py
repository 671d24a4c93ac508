"""Lay out the book's sources with the executed notebooks, for a build that executes nothing.

``make book`` first brings every ``_build/executed/notebooks/NAME.ipynb`` up to date: written
by the nbval run of ``make test`` (``notebooks/conftest.py``), or executed by ``make`` itself
when missing or older than one of the notebook's inputs. This script then copies the
repository's top-level sources (``_config.yml``, ``_toc.yml``, ``book/``, ...; not ``_build``,
``.venv`` or dot-files) to ``OUT``, puts the executed notebooks in ``OUT/notebooks`` and
writes ``OUT/_config.yml`` from ``--config`` (default ``_config.yml``) with
``execute.execute_notebooks: off``, so that Jupyter Book renders those outputs as they are.

    .venv/bin/python scripts/stage_book.py OUT [--config CONFIG] [--executed DIR]
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
SKIP = {"_build", "notebooks"}


def stage(out: Path, config: Path, executed: Path) -> list[str]:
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
    for n in notebooks:
        shutil.copy2(executed / n, out / "notebooks" / n)
    cfg = yaml.safe_load(config.read_text())
    cfg["execute"] = {**(cfg.get("execute") or {}), "execute_notebooks": "off"}
    (out / "_config.yml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return notebooks


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--config", type=Path, default=ROOT / "_config.yml")
    ap.add_argument("--executed", type=Path, default=ROOT / "_build" / "executed" / "notebooks")
    args = ap.parse_args(argv)
    try:
        names = stage(args.out.resolve(), args.config, args.executed)
    except FileNotFoundError as e:
        print(f"stage_book: {e}", file=sys.stderr)
        return 2
    print(f"staged {len(names)} executed notebooks in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
