# Jupyter Book 1.x (Sphinx). Build: make book  (jupyter-book build . -W --keep-going)
title: "cbfkit-book: control barrier functions, reproduced"
author: The cbfkit-book authors
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [".venv/*", "_build/*", "tests/*", "cbfkit/*", "scripts/*", "README.md", "**.ipynb_checkpoints"]

execute:
  execute_notebooks: force      # every notebook is re-executed by every build
  timeout: 600
  allow_errors: false
  exclude_patterns: []

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution
  myst_dmath_double_inline: true

bibtex_bibfiles:
  - book/references.bib

# The book's repository: the ONE place a fork (or the published book) names it (README,
# "Online"). Empty = none: the build then has no launch buttons (Binder, Colab), no repository
# button and no Colab install cells, and says so. To enable them, set url to the public GitHub
# repository (https://github.com/OWNER/REPO) and run `make colab-cells` (scripts/add_colab_cell.py)
# and commit the notebooks; scripts/stage_book.py turns the buttons on from url.
repository:
  url: ""
  branch: main

launch_buttons:
  notebook_interface: jupyterlab   # Binder opens lab/tree/notebooks/NN.ipynb (jupyterlab is pinned)
  binderhub_url: ""                # set from repository.url by scripts/stage_book.py
  colab_url: ""

html:
  use_repository_button: false     # set from repository.url by scripts/stage_book.py
  use_issues_button: false
  home_page_in_navbar: true

latex:
  latex_documents:
    targetname: cbfkit-book.tex

sphinx:
  extra_extensions:
    - sphinx_proof
    - sphinx_exercise
    - sphinx.ext.autodoc       # book/api.md: the API reference from the docstrings
    - sphinx.ext.napoleon      # numpy-style docstring sections
  local_extensions:     # MathJax served from _build/html/_static (offline), SVG output
    mathjax_offline_svg: book/_ext
    bibstyle_authoryear: book/_ext   # bibliography labels author-year, as cited
    api_summary: book/_ext           # book/api.md: docstring summary tables ({api-modules}, {api-members})
    reader_layout: book/_ext         # verdict/paper columns first, unbreakable numbers, numbered chapter refs
  config:
    nb_execution_raise_on_error: true
    nb_render_markdown_format: myst   # markdown outputs (cbfkit.tables) are MyST: captioned {table}s
    nb_execution_show_tb: true
    numfig: true
    math_numfig: true
    math_eqref_format: "({number})"
    bibtex_reference_style: author_year
    bibtex_default_style: authoryear
    html_domain_indices: false      # no unlinked proof index of raw labels (prf-prf.html)
    suppress_warnings: []
    autodoc_member_order: bysource
    autodoc_typehints: none
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_rtype: false
