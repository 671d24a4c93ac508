"""Write the Jupyter Book configuration of the student build (no solutions to the exercises).

Reads ``_config.yml``, sets sphinx-exercise's ``hide_solutions`` (every ``{solution}``
directive is dropped from the output), and removes the three ways the pages would hand out
the notebooks, which contain the solutions: the copied sources (``html_copy_source``), the
download button, the Binder/Colab launch buttons and the repository (button, Colab cells:
the repository holds every solution; ``repository.url`` is emptied, which
scripts/stage_book.py reads as "no repository"). The result goes to ``OUT`` (default
``_build/student_config.yml``), so the student build cannot drift from the main
configuration. Options:

    --execute MODE   override ``execute.execute_notebooks`` (e.g. ``off``: use the stored
                     outputs, which CI checks with nbval)

    .venv/bin/python scripts/student_config.py [OUT] [--execute MODE]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
MODES = ("auto", "force", "cache", "inline", "off")


def relocated(config: dict, root: Path = ROOT) -> dict:
    """``config`` with its ``sphinx.local_extensions`` paths made absolute (from ``root``).

    Jupyter Book resolves them relative to the configuration file; a derived configuration
    written to ``_build/`` (student build, PDF build) would otherwise not find ``book/_ext``."""
    out = dict(config)
    sphinx = dict(out.get("sphinx") or {})
    if sphinx.get("local_extensions"):
        sphinx["local_extensions"] = {name: str((root / path).resolve())
                                      for name, path in sphinx["local_extensions"].items()}
    out["sphinx"] = sphinx
    return out


def student_config(config: dict, execute: str | None = None, root: Path = ROOT) -> dict:
    """``config`` (a parsed ``_config.yml``) with solutions hidden and an optional execution mode."""
    out = relocated(config, root)
    sphinx = dict(out.get("sphinx") or {})
    sphinx["config"] = {**(sphinx.get("config") or {}), "hide_solutions": True,
                        "html_copy_source": False,
                        "html_theme_options": {"use_download_button": False}}
    sphinx["recursive_update"] = True          # merge html_theme_options, do not replace them
    out["sphinx"] = sphinx
    out["launch_buttons"] = {"binderhub_url": "", "colab_url": "", "jupyterhub_url": "",
                             "thebe": False}
    out["repository"] = {**(config.get("repository") or {}), "url": ""}
    out["html"] = {**(config.get("html") or {}), "use_repository_button": False}
    out["title"] = f"{config.get('title', '')} (student edition)".strip()
    if execute is not None:
        if execute not in MODES:
            raise ValueError(f"execute must be one of {MODES}, got {execute!r}")
        out["execute"] = {**(out.get("execute") or {}), "execute_notebooks": execute}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default=str(ROOT / "_build" / "student_config.yml"))
    ap.add_argument("--execute", choices=MODES, default=None)
    args = ap.parse_args(argv)
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(yaml.safe_dump(student_config(config, args.execute), sort_keys=False))
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
