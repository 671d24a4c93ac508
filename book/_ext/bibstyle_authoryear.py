"""Bibliography labels in the author-year form the text cites with (sphinxcontrib-bibtex's
``bibtex_reference_style: author_year``): "[Amertet and Gebresenbet, 2025]", "[Ames et al.,
2019]", not pybtex's alpha labels ("[AG25]"). Registered as the pybtex formatting style
``authoryear`` and selected by ``bibtex_default_style`` in ``_config.yml``."""
from pybtex.plugin import register_plugin
from pybtex.richtext import Text
from pybtex.style.formatting.unsrt import Style as UnsrtStyle
from pybtex.style.labels import BaseLabelStyle


def _last(person) -> str:
    return Text.from_latex(" ".join(person.prelast_names + person.last_names)).render_as("text")


class AuthorYearLabelStyle(BaseLabelStyle):
    def format_labels(self, sorted_entries):
        labels = []
        for entry in sorted_entries:
            people = entry.persons.get("author") or entry.persons.get("editor") or []
            names = [_last(p) for p in people if _last(p) != "others"]
            etal = len(people) > 2 or any(_last(p) == "others" for p in people)
            who = (names[0] + " et al." if etal else " and ".join(names)) if names else entry.key
            labels.append(f"{who}, {entry.fields.get('year', 'n.d.')}")
        seen = {}
        for lab in labels:                     # "LaValle, 2006a", "LaValle, 2006b" if ever needed
            seen[lab] = seen.get(lab, 0) + 1
        count = {}
        for lab in labels:
            if seen[lab] > 1:
                count[lab] = count.get(lab, 0) + 1
                yield lab + "abcdefghijklmnopqrstuvwxyz"[count[lab] - 1]
            else:
                yield lab


class AuthorYearStyle(UnsrtStyle):
    default_label_style = AuthorYearLabelStyle
    default_sorting_style = "author_year_title"


register_plugin("pybtex.style.formatting", "authoryear", AuthorYearStyle)


def setup(app):
    return {"parallel_read_safe": True, "parallel_write_safe": True}
