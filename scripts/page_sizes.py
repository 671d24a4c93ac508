"""Bytes a reader downloads for each page of the built book: the HTML plus the local images and
videos it loads.

Counted per page: the HTML file (embedded ``data:`` images and videos are part of it) and every
file under the build that an ``<img src>``, ``<video src|poster>`` or ``<source src>`` names, each
once. Not counted: the theme's shared ``_static/`` assets (CSS, JS, logos), which every page
shares and the browser caches. The budget is issue 11's "chapters stay under 1 MB" (10^6 bytes).

    .venv/bin/python scripts/page_sizes.py [HTML_DIR=_build/html] [--budget BYTES] [--json FILE]

Prints one line per page (largest first) and exits 1 if a page is over the budget.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

BUDGET = 1_000_000        # bytes per page (issue 11)


class _Media(HTMLParser):
    """The local ``src``/``poster`` references of a page's img, video and source tags."""

    def __init__(self):
        super().__init__()
        self.refs: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag not in ("img", "video", "source"):
            return
        for k, v in attrs:
            if k in ("src", "poster") and v and not v.startswith("data:"):
                self.refs.append(v)


def page_bytes(page: Path, root: Path) -> dict:
    """``{"page", "html", "media", "total"}`` in bytes for one HTML file of the build at ``root``."""
    text = page.read_text(encoding="utf-8", errors="replace")
    parser = _Media()
    parser.feed(text)
    files = set()
    for ref in parser.refs:
        u = urlsplit(ref)
        if u.scheme or u.netloc:           # remote: not part of the offline build
            continue
        f = (page.parent / unquote(u.path)).resolve()
        try:
            rel = f.relative_to(root.resolve())
        except ValueError:
            continue
        if rel.parts and rel.parts[0] == "_static":
            continue
        if f.is_file():
            files.add(f)
    html = page.stat().st_size
    media = sum(f.stat().st_size for f in files)
    return {"page": str(page.relative_to(root)), "html": html, "media": media, "total": html + media}


def measure(root: Path) -> list[dict]:
    """Every page of the build except Sphinx's generated ones (search, genindex), largest first."""
    pages = [p for p in sorted(root.rglob("*.html"))
             if not (p.relative_to(root).parts[0] in ("_static", "_sources", "_images")
                     or p.name in ("search.html", "genindex.html"))]
    return sorted((page_bytes(p, root) for p in pages), key=lambda r: -r["total"])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("html", nargs="?", type=Path, default=Path("_build/html"))
    ap.add_argument("--budget", type=int, default=BUDGET, help="bytes per page (default 1e6)")
    ap.add_argument("--json", type=Path, help="also write the measurements to this file")
    args = ap.parse_args(argv)
    if not (args.html / "index.html").is_file():
        print(f"page_sizes: no {args.html}/index.html (build the book first: make book)", file=sys.stderr)
        return 2
    rows = measure(args.html)
    over = [r for r in rows if r["total"] > args.budget]
    for r in rows:
        flag = "  OVER" if r["total"] > args.budget else ""
        print(f"{r['total'] / 1e6:6.3f} MB  (html {r['html'] / 1e6:5.3f} + media {r['media'] / 1e6:5.3f})"
              f"  {r['page']}{flag}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    print(f"{len(over)} of {len(rows)} pages over {args.budget / 1e6:g} MB")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
