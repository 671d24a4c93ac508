"""Insert (or update) the Colab install cell of every chapter notebook.

Colab opens one notebook from GitHub, without the repository and without the package. The
cell written here installs, on Colab only, ``cbfkit`` from the book's repository together
with the book's pinned numeric stack (``requirements.txt`` of the same branch as pip
constraints). Elsewhere it does nothing and prints nothing; it has no stored output, is
tagged ``colab-setup`` (tests/test_notebooks.py exempts it from the stored-output rule) and
``remove-cell`` (the book does not show it).

The repository URL and branch are read from ``_config.yml`` (``repository: url, branch``),
the one place a fork changes them; re-run this script afterwards. With no repository named
(``url: ""``, the default) there is nothing for Colab to install from: the script removes the
cell from every notebook instead. Idempotent: the cell is
inserted before the first code cell if missing, its source is rewritten if it differs, and
no other cell, output or metadata is touched. A notebook that needs no change is not
rewritten.

Usage: ``python scripts/add_colab_cell.py [--check] [NOTEBOOK ...]`` (default: all of
``notebooks/*.ipynb``); ``--check`` exits 1 if a notebook would change. Standard library only.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TAG = "colab-setup"
TAGS = [TAG, "remove-cell"]


def repository(config: Path = ROOT / "_config.yml") -> tuple[str, str]:
    """``(url, branch)`` of the ``repository:`` block of the Jupyter Book config."""
    text = config.read_text()
    block = re.search(r"^repository:\s*\n((?:[ \t]+.*\n?)+)", text, re.M)
    if block is None:
        raise SystemExit(f"{config}: no 'repository:' block")
    fields = dict(re.findall(r"^[ \t]+(\w+):[ \t]*(\S+)", block.group(1), re.M))
    url = fields.get("url", "").strip("\"'").rstrip("/")
    branch = fields.get("branch", "main").strip("\"'")
    if not url:
        return "", branch                  # no repository named: no Colab cells
    m = re.fullmatch(r"https://github\.com/([\w.-]+)/([\w.-]+?)(\.git)?", url)
    if m is None:
        raise SystemExit(f"{config}: repository.url must be https://github.com/OWNER/REPO, got {url!r}")
    return f"https://github.com/{m.group(1)}/{m.group(2)}", branch


def cell_source(url: str, branch: str) -> str:
    """Source of the install cell for the repository ``url`` at ``branch``."""
    raw = url.replace("https://github.com/", "https://raw.githubusercontent.com/", 1)
    return (
        "# Colab only (does nothing elsewhere): install cbfkit and the book's pinned numeric stack.\n"
        "# Written by scripts/add_colab_cell.py from _config.yml (repository url and branch).\n"
        "import sys\n"
        "if \"google.colab\" in sys.modules:\n"
        f"    %pip install -q -c {raw}/{branch}/requirements.txt \"cbfkit-book[notebooks,ompl] @ git+{url}@{branch}\""
    )


def _is_setup(cell: dict) -> bool:
    return TAG in cell.get("metadata", {}).get("tags", [])


def update(nb: dict, source: str | None) -> bool:
    """Put the install cell with ``source`` into notebook ``nb`` (in place), or remove it when
    ``source`` is None (no repository named); True if it changed."""
    cells = nb["cells"]
    found = [i for i, c in enumerate(cells) if _is_setup(c)]
    if len(found) > 1:
        raise SystemExit(f"more than one cell tagged {TAG!r}: {found}")
    if source is None:
        for i in reversed(found):
            del cells[i]
        return bool(found)
    lines = source.splitlines(True)
    if found:
        cell = cells[found[0]]
        changed = False
        if cell["source"] != lines:
            cell["source"] = lines
            changed = True
        tags = cell["metadata"].setdefault("tags", [])
        for t in TAGS:
            if t not in tags:
                tags.append(t)
                changed = True
        return changed
    at = next((i for i, c in enumerate(cells) if c["cell_type"] == "code"), len(cells))
    cell = {"cell_type": "code", "execution_count": None, "id": TAG,
            "metadata": {"tags": list(TAGS)}, "outputs": [], "source": lines}
    if (nb.get("nbformat", 4), nb.get("nbformat_minor", 0)) < (4, 5):
        del cell["id"]                     # cell ids exist from nbformat 4.5 on
    cells.insert(at, cell)
    return True


def process(path: Path, source: str | None, check: bool = False) -> bool:
    """Update one notebook file; True if it changed (or, with ``check``, would change)."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    if not update(nb, source):
        return False
    if not check:
        path.write_text(json.dumps(nb, sort_keys=True, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="*", type=Path)
    ap.add_argument("--check", action="store_true", help="report, do not write; exit 1 if a notebook would change")
    args = ap.parse_args(argv)
    paths = args.notebooks or sorted((ROOT / "notebooks").glob("*.ipynb"))
    url, branch = repository()
    source = cell_source(url, branch) if url else None
    changed = [p for p in paths if process(p, source, check=args.check)]
    verb = "would change" if args.check else "updated"
    where = f"{url} @ {branch}" if url else "no repository named in _config.yml (Colab cells removed)"
    print(f"{where}: {verb} {len(changed)} of {len(paths)} notebooks"
          + ("".join(f"\n  {p.name}" for p in changed)))
    return 1 if (args.check and changed) else 0


if __name__ == "__main__":
    sys.exit(main())
