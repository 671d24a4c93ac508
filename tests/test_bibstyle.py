"""The bibliography's labels are the author-year form the text cites with (book/_ext)."""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pybtex = pytest.importorskip("pybtex")


def test_labels_match_the_author_year_citations():
    from pybtex.database import parse_file

    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    try:
        import bibstyle_authoryear as B
    finally:
        sys.path.pop(0)
    bib = parse_file(str(ROOT / "book" / "references.bib"))
    labels = dict(zip(bib.entries, B.AuthorYearLabelStyle().format_labels(bib.entries.values())))
    assert labels["amertet2025"] == "Amertet and Gebresenbet, 2025"
    assert labels["lian2024"] == "Lian, 2024"
    assert labels["ames2019"] == "Ames et al., 2019"
    assert labels["sucan2012"].startswith("Şucan et al.")
    assert len(set(labels.values())) == len(labels)          # no two entries share a label
    from pybtex.plugin import find_plugin
    assert find_plugin("pybtex.style.formatting", "authoryear") is B.AuthorYearStyle
