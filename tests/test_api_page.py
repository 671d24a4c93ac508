"""book/api.md, the API reference: summaries are whole first paragraphs (not autosummary's first
sentence, which ended at "eq."), every library module has its table, and no paper module is
listed."""
from __future__ import annotations

import importlib
import importlib.util
import re
from pathlib import Path

import cbfkit

ROOT = Path(__file__).resolve().parents[1]
PAGE = (ROOT / "book" / "api.md").read_text()
LIBRARY = ("qp", "filters", "barriers", "autodiff", "dynamics", "sim", "wmr", "multi_agent", "hocbf", "mpc.dcbf", "mpc.adaptive",
           "clf_cbf", "reachability.grid", "reachability.hj", "reachability.filters", "analysis.equilibria",
           "analysis.qp_verification", "planning", "scenes", "metrics", "status", "tables", "plotting", "errors")

_spec = importlib.util.spec_from_file_location("api_summary", ROOT / "book" / "_ext" / "api_summary.py")
api_summary = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(api_summary)


def test_summary_is_the_whole_first_paragraph():
    text = api_summary.first_paragraph(cbfkit.unicycle)
    assert text.startswith("Unicycle (paper A eq. 1): state") and "\n" not in text
    assert api_summary.first_paragraph(cbfkit.single_integrator).endswith("an integer.")


def test_public_members_are_the_modules_own_classes_and_functions():
    from cbfkit import filters, qp, tables

    names = api_summary.public_members(qp)
    assert "cbf_qp" in names and "SafetyFilter" not in names and "np" not in names
    assert "SafetyFilter" in api_summary.public_members(filters)
    assert "MARK_OK" not in api_summary.public_members(tables)        # constants are not listed
    assert all(n in tables.__all__ for n in api_summary.public_members(tables))


def test_every_library_module_has_a_section_and_no_paper_module_is_listed():
    listed = re.findall(r"^   cbfkit\.([\w.]+)$", PAGE.split(".. api-modules::")[1].split("```")[0], re.M)
    assert tuple(listed) == LIBRARY
    for m in LIBRARY:
        assert f"(api-cbfkit-{m.replace('.', '-')})=" in PAGE and f".. api-members:: cbfkit.{m}\n" in PAGE
    for paper in ("scenarios", "experiments", "papers", "amertet", "lian"):
        assert f"cbfkit.{paper}" not in PAGE


def test_the_intro_is_written_once():
    assert "automodule:: cbfkit\n" not in PAGE       # the package docstring repeated the intro
    assert "autosummary" not in PAGE


def test_every_listed_module_has_something_to_tabulate():
    """An empty api-members table is a Sphinx error ("list-table" without content): every module
    has public classes/functions, or (cbfkit.status) constants in its ``__all__``."""
    for m in LIBRARY:
        mod = importlib.import_module(f"cbfkit.{m}")
        assert api_summary.public_members(mod) or getattr(mod, "__all__", None), m
