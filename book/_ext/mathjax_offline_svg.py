"""Sphinx extension: MathJax 3 with SVG output, served from the built book (offline reading).

``sphinx-mathjax-offline`` (pinned in requirements.txt) copies its packaged MathJax 3.2.2
into ``_build/html/_static/mathjax`` and points Sphinx at the CHTML component, which loads
web fonts. This extension loads it and then selects the SVG component of the same copy,
which draws glyphs as paths and needs no fonts. (Setting ``mathjax_path`` in _config.yml
does not work: the package assigns it in its ``setup``, which wins over the config.)
"""


def setup(app):
    app.setup_extension("sphinx-mathjax-offline")
    app.config.mathjax_path = "mathjax/tex-svg.js"   # relative: _static/mathjax/tex-svg.js
    return {"parallel_read_safe": True, "parallel_write_safe": True}
