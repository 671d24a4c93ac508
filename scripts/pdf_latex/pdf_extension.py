"""Sphinx extension of the PDF build only (``scripts/pdf_book.py``).

**Numbers as in the HTML book.** sphinx-jupyterbook-latex sets ``numfig_secnum_depth = 2``
when the table of contents has parts, so the first exercise of chapter 1 would be
"Exercise 1.5.1" in the PDF and "Exercise 1.1" in the HTML book; it is set back to the
HTML book's value (after that extension, at ``builder-inited``).

**Wide tables wrap.** Sphinx typesets a table without ``:widths:`` as ``longtable`` with ``l`` columns when it has
more than 30 rows, so the claims ledger and the long comparison tables run off the page. For
the LaTeX builders this gives every table whose widest cells add up to more than a line the
column widths of :func:`column_weights`, which Sphinx turns into wrapping ``\\X`` columns.
Narrow tables keep Sphinx's own layout. The HTML build does not load this extension.
"""
from __future__ import annotations

from docutils import nodes

HTML_SECNUM_DEPTH = 1     # the HTML build's: Sphinx's default, not set in _config.yml
LINE = 90                 # characters of body text per line, about
WORD_CAP = 25             # a longer word (a URL, a test name) may wrap inside its column
MAX = 60                  # characters: a column wants at most this much


def column_weights(rows: list[list[str]], ncols: int) -> list[int]:
    """Column widths in characters that add up to about ``LINE``.

    Each column first gets its longest word plus 2 (at most ``WORD_CAP``), so no word is
    cut; what is left of the line goes to the columns in proportion to how much more their
    longest cell (at most ``MAX``) needs.
    """
    need = [1] * ncols
    want = [1] * ncols
    for row in rows:
        for j, text in enumerate(row[:ncols]):
            words = text.split() or [""]
            need[j] = max(need[j], min(WORD_CAP, max(map(len, words)) + 2))
            want[j] = max(want[j], min(MAX, len(text)))
    want = [max(w, n) for w, n in zip(want, need)]
    spare, extra = LINE - sum(need), sum(w - n for w, n in zip(want, need))
    if spare <= 0 or extra == 0:
        return need
    return [n + round(spare * (w - n) / extra) for w, n in zip(want, need)]


def _rows(tgroup: nodes.tgroup) -> list[list[str]]:
    return [[entry.astext() for entry in row.findall(nodes.entry)]
            for row in tgroup.findall(nodes.row)]


def set_widths(app, doctree, docname) -> None:
    if app.builder.format != "latex":
        return
    for table in doctree.findall(nodes.table):
        if "colwidths-given" in table.get("classes", []):
            continue
        for tgroup in table.findall(nodes.tgroup):
            colspecs = list(tgroup.findall(nodes.colspec))
            rows = _rows(tgroup)
            longest = [max([len(r[j]) for r in rows if j < len(r)] or [0])
                       for j in range(len(colspecs))]
            if sum(longest) + 3 * len(colspecs) <= LINE:       # fits on a line as it is
                continue
            for spec, w in zip(colspecs, column_weights(rows, len(colspecs))):
                spec["colwidth"] = w
            table["classes"] = table.get("classes", []) + ["colwidths-given"]


def html_numbering(app) -> None:
    if app.builder.format == "latex":
        app.config.numfig_secnum_depth = HTML_SECNUM_DEPTH


def setup(app):
    app.connect("builder-inited", html_numbering, priority=900)   # after jupyterbook-latex
    app.connect("doctree-resolved", set_widths)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
