"""Summary tables of the API page (book/api.md), from the docstrings.

Sphinx's autosummary shows the first *sentence* of a docstring and cuts it at the first full
stop, so "Unicycle (paper A eq. 1): state ..." became "Unicycle (paper A eq.". These
directives (reStructuredText; in book/api.md inside ``{eval-rst}`` blocks) show the whole first
*paragraph* (the numpy-style summary) instead:

``.. api-modules::``
    content: one module name per line; a two-column table (module, the first paragraph of its
    docstring), each module linked to the section of the page that documents it.
``.. api-members:: MODULE``
    a two-column table of MODULE's public classes and functions (``__all__`` when the module
    has one, else the classes and functions defined in it, in source order), or only the
    names listed in the content; a module without classes and functions (``cbfkit.status``)
    gets a table of the constants in its ``__all__`` and their values. A name of the top-level API (``cbfkit.NAME``, documented in
    full on the page) links to its entry; the others are shown as code.
"""
from __future__ import annotations

import importlib
import inspect

from docutils import nodes
from docutils.parsers.rst import Directive, directives
from docutils.statemachine import StringList


def first_paragraph(obj) -> str:
    """The docstring's first paragraph, on one line ('' without a docstring); a ``|`` outside
    inline literals is escaped (``|x|`` is an absolute value, not a substitution)."""
    doc = inspect.getdoc(obj) or ""
    text = " ".join(doc.strip().split("\n\n", 1)[0].split())
    parts = text.split("``")
    return "``".join(p if k % 2 else p.replace("|", "\\|") for k, p in enumerate(parts))


def public_members(module) -> list[str]:
    """Classes and functions of ``module``: ``__all__``, else those defined in it (source order)."""
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n, o in vars(module).items()
                 if not n.startswith("_") and getattr(o, "__module__", None) == module.__name__]
    return [n for n in names if inspect.isclass(getattr(module, n)) or inspect.isfunction(getattr(module, n))]


def _table(rows: list[tuple[str, str]], widths: str = "30 70") -> list[str]:
    lines = [".. list-table::", "   :widths: " + widths, "   :class: api-summary", ""]
    for name, text in rows:
        lines += [f"   * - {name}", f"     - {text or ' '}"]
    return lines


class _Base(Directive):
    has_content = True

    def _render(self, lines: list[str]) -> list[nodes.Node]:
        node = nodes.container()
        self.state.nested_parse(StringList(lines, source="api-summary"), self.content_offset, node)
        return node.children


class ApiModules(_Base):
    has_content = True

    def run(self):
        rows = []
        for name in (line.strip() for line in self.content if line.strip()):
            mod = importlib.import_module(name)
            rows.append((f":ref:`{name} <api-{name.replace('.', '-')}>`", first_paragraph(mod)))
        return self._render(_table(rows, "22 78"))


class ApiMembers(_Base):
    required_arguments = 1
    has_content = True

    def run(self):
        import cbfkit

        modname = self.arguments[0]
        mod = importlib.import_module(modname)
        names = [n for line in self.content for n in line.split()] or public_members(mod)
        rows = []
        if not names:                    # a module of constants only (cbfkit.status): name = value
            rows = [(f"``{n}``", f"``{getattr(mod, n)!r}``") for n in getattr(mod, "__all__", ())]
        for n in names:
            obj = getattr(mod, n)
            label = f"{n}()" if inspect.isfunction(obj) else n
            if getattr(cbfkit, n, None) is obj:           # documented in full on the page
                rows.append((f":py:obj:`{label} <cbfkit.{n}>`", first_paragraph(obj)))
            else:
                rows.append((f"``{label}``", first_paragraph(obj)))
        return self._render(_table(rows))


def setup(app):
    app.add_directive("api-modules", ApiModules)
    app.add_directive("api-members", ApiMembers)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
