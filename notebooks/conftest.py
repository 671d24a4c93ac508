"""nbval hooks for the chapter notebooks.

Cells tagged ``nbval-needs-ompl`` (chapter 9's cross-check against OMPL, an optional
package) are executed everywhere, but their stored output, computed with OMPL, is compared
only where OMPL is installed; without it they print what is skipped instead.
"""
from cbfkit.planning import ompl_available

NEEDS_OMPL = "nbval-needs-ompl"


def pytest_collection_modifyitems(items):
    if ompl_available():
        return
    for item in items:
        cell = getattr(item, "cell", None)
        if cell is not None and NEEDS_OMPL in cell.get("metadata", {}).get("tags", []):
            item.options["check"] = False
