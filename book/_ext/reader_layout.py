"""Sphinx extension: what the reader sees of tables, numbers and chapter references.

Applied to the resolved doctree, so the HTML book, the student edition and the PDF agree and
no stored notebook output changes:

* **Verdict and paper columns first.** In a result table (class ``cbfkit-table``, from
  ``cbfkit.tables``) of more than four columns, the columns whose header starts with
  "verdict" or "paper" are moved right after the row-key columns (the first column and the
  identifier columns that follow it: N, gamma, table, ...). At phone width the first column
  stays in view (``_static/cbfkit.css``: sticky) and the verdicts and the paper's values are
  the next thing seen, not off the right edge.
* **Numbers do not break.** A number with a sign or an exponent in a table cell
  ("-1.99e-09", ">= -1.00e-06") is wrapped in ``<span class="cbfkit-nowrap">``, so it never
  wraps at its hyphen.
* **Chapter references carry their number.** A ``{doc}`` reference to a numbered chapter
  that shows the chapter's title prints "6 (Equilibria of ...)" after the word "chapter",
  "Chapter 6 (...)" elsewhere, instead of the bare title.
"""
from __future__ import annotations

import re

from docutils import nodes

KEY_HEADERS = {"n", "γ", "table", "method", "case", "mode", "signal", "metric", "a₁", "a₂"}
MOVED = re.compile(r"^(verdict|paper)", re.I)
NUMBER = re.compile(r"[−-]?\d+(?:\.\d+)?(?:e[−+-]?\d+)|[−-]\d+(?:\.\d+)?")


def column_order(headers: list[str]) -> list[int]:
    """The new order of the columns with ``headers``: row keys, then verdict/paper, then the rest."""
    n = len(headers)
    if n <= 4:
        return list(range(n))
    keys = 1
    while keys < n and headers[keys].strip().lower() in KEY_HEADERS:
        keys += 1
    moved = [j for j in range(keys, n) if MOVED.match(headers[j].strip())]
    if not moved:
        return list(range(n))
    rest = [j for j in range(keys, n) if j not in moved]
    return list(range(keys)) + moved + rest


def _reorder(table: nodes.table) -> None:
    for tgroup in table.findall(nodes.tgroup):
        head = next(iter(tgroup.findall(nodes.thead)), None)
        if head is None:
            continue
        head_rows = list(head.findall(nodes.row))
        if len(head_rows) != 1:
            return
        headers = [e.astext() for e in head_rows[0].children]
        order = column_order(headers)
        if order == list(range(len(headers))):
            return
        rows = list(tgroup.findall(nodes.row))
        if any(len(r.children) != len(headers) for r in rows):
            return                                   # spanning cells: leave the table alone
        for row in rows:
            cells = list(row.children)
            row.children = []
            for j in order:
                row.append(cells[j])
        specs = [c for c in tgroup.children if isinstance(c, nodes.colspec)]
        if len(specs) == len(headers):
            others = [c for c in tgroup.children if not isinstance(c, nodes.colspec)]
            tgroup.children = []
            for j in order:
                tgroup.append(specs[j])
            for c in others:
                tgroup.append(c)


def _nowrap_numbers(table: nodes.table) -> None:
    for entry in table.findall(nodes.entry):
        for text in list(entry.findall(nodes.Text)):
            s = str(text)
            if not NUMBER.search(s) or isinstance(text.parent, (nodes.literal, nodes.math)):
                continue
            parts, last = [], 0
            for m in NUMBER.finditer(s):
                if m.start() > last:
                    parts.append(nodes.Text(s[last:m.start()]))
                parts.append(nodes.inline(m.group(), m.group(), classes=["cbfkit-nowrap"]))
                last = m.end()
            if last < len(s):
                parts.append(nodes.Text(s[last:]))
            parent = text.parent
            i = parent.index(text)
            parent.children[i:i + 1] = parts
            for p in parts:
                p.parent = parent


def _text_before(node: nodes.Node) -> str:
    parent = node.parent
    if parent is None:
        return ""
    i = parent.index(node)
    return "".join(c.astext() for c in parent.children[max(0, i - 2):i])[-20:]


def on_doctree_resolved(app, doctree, docname) -> None:
    for table in doctree.findall(nodes.table):
        classes = table.get("classes", [])
        if "cbfkit-table" in classes:
            _reorder(table)
        _nowrap_numbers(table)
    _number_refs(app, doctree, docname)


def _number_refs(app, doctree, docname) -> None:
    import posixpath
    secnumbers = getattr(app.env, "toc_secnumbers", {})
    suffix = getattr(app.builder, "out_suffix", ".html")
    base = posixpath.dirname(docname)
    for ref in list(doctree.findall(nodes.reference)):
        if not ref.get("internal"):
            continue
        if not any({"doc", "std-doc"} & set(getattr(c, "get", lambda *_: [])("classes", []))
                   for c in ref.children):
            continue
        uri = ref.get("refuri", "")
        target = uri.split("#", 1)[0]
        if "refid" in ref or not target:
            continue
        if target.startswith("%"):                   # the LaTeX builder's document URIs
            target_doc = target[1:]
        else:
            stem = target[:-len(suffix)] if suffix and target.endswith(suffix) else target
            target_doc = posixpath.normpath(posixpath.join(base, stem))
        number = secnumbers.get(target_doc, {}).get("")
        if not number:
            continue
        title = ref.astext()
        own = app.env.titles.get(target_doc)
        if own is None or title != own.astext():     # a reference with its own words: keep them
            continue
        label = ".".join(map(str, number))
        chapter_said = re.search(r"chapters?\s*$|ch\.\s*$", _text_before(ref), re.I)
        new = f"{label} ({title})" if chapter_said else f"Chapter {label} ({title})"
        inner = ref.children[0] if len(ref.children) == 1 and isinstance(ref.children[0], nodes.inline) else ref
        inner.children = []
        inner.append(nodes.Text(new))


def setup(app):
    app.connect("doctree-resolved", on_doctree_resolved)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
