"""Tables of results, "ours beside the paper's": one helper for every chapter and the CLI.

A :class:`Table` is a list of row dicts and a list of :class:`Column` specs (one number format
per column).  It shows itself two ways:

- in the book, as a MyST ``{table}`` directive with a numbered caption and a label, so the
  text can cite it with ``{numref}`` (``_repr_markdown_``; the book renders markdown outputs
  as MyST, ``nb_render_markdown_format: myst`` in ``_config.yml``);
- as plain text of fixed width (``repr``), which is what nbval compares and what the claims
  ledger searches for its numbers (:func:`text`: the one plain-text table formatter, used by
  ``cbfkit.cli``, the scripts and the claims listing).

Match columns hold booleans; they are drawn as ✓ / ✗ (``None`` as a dash).
"""
from __future__ import annotations

import math
import dataclasses
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from .errors import CbfkitError

__all__ = ["Column", "Table", "table", "text", "cell", "mark", "pm", "fields_table", "MARK_OK", "MARK_BAD"]

MARK_OK, MARK_BAD, MARK_NONE = "✓", "✗", "–"


def mark(ok: bool | None) -> str:
    """✓ for a match, ✗ for a mismatch, a dash for "not compared" (``None``)."""
    if ok is None:
        return MARK_NONE
    return MARK_OK if bool(ok) else MARK_BAD


def cell(v: Any, fmt: str | Callable[[Any], str] | None = None) -> str:
    """One cell as text.

    ``fmt`` is a format spec (``".4g"``, ``".2f"``, ``"d"``), a callable, or ``None`` for the
    default (a missing value, ``None``, is ``-`` whatever the format): floats with 6 significant digits, booleans as match marks, dicts as
    ``{k=v, ...}``, ``None`` as ``-``.  Non-finite floats are printed as they are.
    """
    if v is None:
        return "-"
    if callable(fmt):
        return fmt(v)
    if isinstance(v, (bool, np.bool_)):
        return mark(bool(v))
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}={cell(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (float, np.floating)) and not math.isfinite(v):
        return str(float(v))
    if fmt is not None and not isinstance(v, str):
        return format(v, fmt)
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    return str(v)


def pm(v: float | None, std: float | None = None, fmt: str = ".2f") -> str:
    """``mean ± std`` with one format for both (``std`` omitted when ``None`` or 0, as for a
    single run); ``undef.`` for a missing or non-finite mean.

    >>> pm(14.55, 0.388), pm(15.45), pm(15.45, 0.0), pm(float("nan"))
    ('14.55 ± 0.39', '15.45', '15.45', 'undef.')
    """
    if v is None or not math.isfinite(float(v)):
        return "undef."
    s = format(float(v), fmt)
    if std is not None and math.isfinite(float(std)) and std > 0:
        s += " ± " + format(float(std), fmt)
    return s


@dataclass(frozen=True)
class Column:
    """A column of a :class:`Table`.

    Parameters
    ----------
    key : the row-dict key
    header : the column heading (default ``key``)
    fmt : format spec or callable for every cell of the column (default: :func:`cell`'s)
    align : ``"left"``, ``"right"`` or ``"center"`` (default: right for numbers)
    """

    key: str
    header: str | None = None
    fmt: str | Callable[[Any], str] | None = None
    align: str | None = None

    def __post_init__(self):
        if self.align not in (None, "left", "right", "center"):
            raise CbfkitError(f"align must be 'left', 'right' or 'center', got {self.align!r}")

    @property
    def title(self) -> str:
        return self.key if self.header is None else self.header


def _escape(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


@dataclass(frozen=True)
class Table:
    """Rows and column specs; shown as a captioned MyST table in the book, as text elsewhere."""

    rows: tuple[dict, ...]
    columns: tuple[Column, ...]
    caption: str | None = None
    name: str | None = None

    def cells(self) -> list[list[str]]:
        return [[cell(r.get(c.key), c.fmt) for c in self.columns] for r in self.rows]

    def _aligns(self) -> list[str]:
        out = []
        for j, c in enumerate(self.columns):
            if c.align is not None:
                out.append(c.align)
                continue
            vals = [r.get(c.key) for r in self.rows if r.get(c.key) is not None]
            num = vals and all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in vals)
            marks = vals and all(isinstance(v, (bool, np.bool_)) for v in vals)
            out.append("right" if num else "center" if marks else "left")
        return out

    def text(self) -> str:
        """Fixed-width plain text (two spaces between columns); the caption on top."""
        if not self.rows:
            return "(no rows)"
        heads = [c.title for c in self.columns]
        body = self.cells()
        w = [max(len(h), *(len(r[i]) for r in body)) for i, h in enumerate(heads)]
        lines = [self.caption] if self.caption else []
        lines.append("  ".join(h.ljust(w[i]) for i, h in enumerate(heads)).rstrip())
        lines += ["  ".join(x.ljust(w[i]) for i, x in enumerate(r)).rstrip() for r in body]
        return "\n".join(lines)

    def markdown(self) -> str:
        """A MyST ``{table}`` directive (caption, ``:name:``) around a pipe table."""
        rule = {"left": ":--", "right": "--:", "center": ":-:"}
        heads = [_escape(c.title) for c in self.columns]
        lines = ["| " + " | ".join(heads) + " |",
                 "|" + "|".join(rule[a] for a in self._aligns()) + "|"]
        lines += ["| " + " | ".join(_escape(x) for x in r) + " |" for r in self.cells()]
        body = "\n".join(lines)
        if self.caption is None:
            return body
        head = f"```{{table}} {_escape(self.caption)}\n"
        if self.name:
            head += f":name: {self.name}\n"
        head += ":class: cbfkit-table\n"
        return head + "\n" + body + "\n```\n"

    def _repr_markdown_(self) -> str:
        return self.markdown()

    def __repr__(self) -> str:
        return self.text()

    __str__ = text


def table(rows: Sequence[dict], columns: Sequence[Column | str] | None = None, *,
          caption: str | None = None, name: str | None = None) -> Table:
    """A :class:`Table` of ``rows`` (dicts).

    Parameters
    ----------
    rows : the rows, one dict each
    columns : :class:`Column` specs or plain keys; default: every key, in first-seen order
    caption : the numbered caption in the book (``Table N.k`` is added by Sphinx)
    name : the label for ``{numref}`` (e.g. ``"tab-ch02-table1"``); needs a caption

    Raises
    ------
    CbfkitError : a column key no row has, or a name without a caption
    """
    rows = tuple(dict(r) for r in rows)
    if columns is None:
        columns = list(dict.fromkeys(k for r in rows for k in r))
    cols = tuple(c if isinstance(c, Column) else Column(str(c)) for c in columns)
    keys = {k for r in rows for k in r}
    missing = [c.key for c in cols if rows and c.key not in keys]
    if missing:
        raise CbfkitError(f"columns {missing} occur in no row (keys: {sorted(keys)})")
    if name is not None and caption is None:
        raise CbfkitError(f"table name {name!r} needs a caption (the label is the caption's)")
    return Table(rows, cols, caption, name)


def text(rows: Sequence[dict], columns: Sequence[Column | str] | None = None) -> str:
    """Plain-text table of row dicts (columns: the union of keys, in first-seen order)."""
    return table(rows, columns).text()


def fields_table(objs: dict[str, Any], *, caption: str, name: str | None = None) -> Table:
    """The fields of dataclass instances side by side: one row per field, one column per object.

    Parameters
    ----------
    objs : column heading -> dataclass instance (e.g. ``{"case I": CASE1, "case II": CASE2}``);
        the rows are the fields of the first, in declaration order (a field another object
        lacks is shown as ``-``)
    caption, name : as for :func:`table`

    Raises
    ------
    CbfkitError : no objects, or an object that is not a dataclass instance
    """
    if not objs:
        raise CbfkitError("fields_table needs at least one object, got none")
    for label, o in objs.items():
        if not dataclasses.is_dataclass(o) or isinstance(o, type):
            raise CbfkitError(f"fields_table: {label!r} must be a dataclass instance, "
                              f"got {type(o).__name__}")
    first = next(iter(objs.values()))
    rows = [{"field": f.name, **{label: getattr(o, f.name, None) for label, o in objs.items()}}
            for f in dataclasses.fields(first)]
    cols = [Column("field", "field")] + [Column(label, align="left") for label in objs]
    return table(rows, cols, caption=caption, name=name)

