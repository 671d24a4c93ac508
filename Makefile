# cbfkit-book: two commands do everything on a fresh clone (only python3 needed).
#   make book   -> .venv, install, execute every notebook, build _build/html (-W)
#   make book-student -> the same without the solutions to the exercises, _build/student/html
#   make test   -> .venv, install, unit tests + nbval over the committed notebooks
# Each notebook is executed once per CI run: make test's nbval run writes every notebook whose
# cells all passed to _build/executed/notebooks/ (notebooks/conftest.py), and make book builds
# from those files when they are newer than every input (notebook, cbfkit/, pins, venv);
# it executes the others itself (all of them on a fresh clone).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
NBVAL  := --nbval --nbval-current-env --nbval-sanitize-with notebooks/sanitize.cfg --nbval-cell-timeout=600
JOBS   ?= 2
PYTEST := $(BIN)/python -m pytest -p no:cacheprovider -n $(JOBS) --dist loadfile --no-loadscope-reorder
NOTEBOOKS := $(sort $(wildcard notebooks/*.ipynb))
EXECUTED  := $(NOTEBOOKS:notebooks/%=_build/executed/notebooks/%)
NB_INPUTS := $(shell find cbfkit -type f ! -path '*/__pycache__/*') requirements.txt pyproject.toml $(STAMP)

.PHONY: book book-student test unit nbval executed lab clean freeze lock check-platforms colab-cells bench sensitivity
UV     ?= $(firstword $(wildcard $(BIN)/uv) uv)
# The universal lock: requirements.txt holds one pin per package for every platform, with
# environment markers where a package is platform- or version-specific.
LOCK   := --universal --python-version 3.11 --extra reach --extra book --extra test --extra certify

$(STAMP): requirements.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	@# uv is 3-6x faster than pip here; fall back to plain pip if it cannot be had.
	@if $(BIN)/python -m pip install -q uv >/dev/null 2>&1 && $(BIN)/uv --version >/dev/null 2>&1; then \
	  echo "installing with uv"; \
	  $(BIN)/uv pip install -q --python $(BIN)/python -r requirements.txt && \
	  $(BIN)/uv pip install -q --python $(BIN)/python --no-deps -e . ; \
	else \
	  echo "installing with pip"; \
	  $(BIN)/python -m pip install -q -r requirements.txt && \
	  $(BIN)/python -m pip install -q --no-deps -e . ; \
	fi
	@touch $(STAMP)

# An executed notebook is up to date when newer than its inputs; otherwise execute it (timeout and
# errors as the book's execute settings: 600 s per cell, a failing cell fails). Its time stamp
# is the start of the execution, so an input edited meanwhile makes it stale.
_build/executed/notebooks/%.ipynb: notebooks/%.ipynb $(NB_INPUTS)
	@mkdir -p $(@D)
	@t=$$(date +%s.%N); echo "executing $<"; \
	$(BIN)/jupyter nbconvert --log-level=WARN --to notebook --execute --ExecutePreprocessor.timeout=600 \
	  --output-dir $(@D) --output .$*.tmp $< && touch -d @$$t $(@D)/.$*.tmp.ipynb && mv $(@D)/.$*.tmp.ipynb $@

# The appendix "Using cbfkit on your own robot" runs examples/own_robot.py.
_build/executed/notebooks/own_robot.ipynb: examples/own_robot.py

executed: $(EXECUTED)

# The book renders the executed notebooks (scripts/stage_book.py: a copy of the sources with
# them, execute_notebooks: off); Sphinx warnings are errors, and so is a page that loads more
# than 1 MB (HTML + its images and videos, scripts/page_sizes.py).
book: $(STAMP)
	@$(MAKE) --no-print-directory -j$(JOBS) executed
	rm -rf _build/html _build/.doctrees _build/jupyter_execute
	$(BIN)/python scripts/stage_book.py _build/src
	$(BIN)/jupyter-book build _build/src --path-output . -W --keep-going
	$(BIN)/python scripts/page_sizes.py _build/html   # each page + its images/videos < 1 MB (issue 11)

# The same book without the solutions to the exercises (sphinx-exercise's hide_solutions),
# for students: _build/student/html. The configuration is _config.yml plus that option.
book-student: $(STAMP)
	@$(MAKE) --no-print-directory -j$(JOBS) executed
	rm -rf _build/student _build/student_config.yml
	$(BIN)/python scripts/student_config.py _build/student_config.yml --execute off
	$(BIN)/python scripts/stage_book.py _build/student_src --config _build/student_config.yml --student
	$(BIN)/jupyter-book build _build/student_src --path-output _build/student -W --keep-going
	mv _build/student/_build/html _build/student/html

# The whole book as two PDFs, _build/pdf/book.pdf and _build/pdf/book-student.pdf (no solutions),
# typeset by XeLaTeX from the stored notebook outputs (nothing is re-executed; README, "The PDF").
# LaTeX comes from the distribution's packages: without it this stops at once with one line
# naming the Debian packages (.ci/run installs them when it runs as root).
.PHONY: pdf browser-check
pdf:
	@$(PYTHON) scripts/pdf_book.py --check-latex
	@$(MAKE) --no-print-directory $(STAMP)
	$(BIN)/python scripts/pdf_book.py

# The built book in headless Chromium (Debian's chromium), offline, at 400 px: math typeset, no
# external load, no page wider than the screen, every video plays, no unconfigured repository
# linked (scripts/check_site.py); the student edition also without a solution on any page.
browser-check: $(STAMP)
	$(BIN)/python scripts/check_site.py _build/html
	@if [ -f _build/student/html/index.html ]; then $(BIN)/python scripts/check_site.py _build/student/html --student; fi

# JOBS pytest-xdist workers, one test file or notebook per worker at a time (--dist loadfile
# keeps a notebook's cells in one kernel), in the order given: the notebooks (the longest work) first.
# TEST_PATHS narrows a run (make test TEST_PATHS="notebooks/01_cbf_basics.ipynb tests/test_core.py").
TEST_PATHS ?= notebooks tests
test: $(STAMP)
	$(PYTEST) --durations=15 $(NBVAL) $(TEST_PATHS)

unit: $(STAMP)
	$(PYTEST) tests

nbval: $(STAMP)
	$(PYTEST) $(NBVAL) notebooks

lab: $(STAMP)
	$(BIN)/jupyter lab notebooks

# Every scripts/bench_*.py (each writes _build/bench/<topic>.json, ratios against a baseline
# measured in the same run), BENCH_PASSES times (kept in _build/bench/pass<p>/), then one table
# and _build/bench.json, each figure from its quietest pass (scripts/bench_report.py).
# make bench BENCH_ARGS=--quick BENCH_PASSES=1: seconds each.
BENCH_ARGS ?=
BENCH_PASSES ?= 3
bench: $(STAMP)
	@rm -rf _build/bench; mkdir -p _build/bench; fail=""; \
	for p in $$(seq 1 $(BENCH_PASSES)); do \
	  for f in scripts/bench_*.py; do \
	    case $$f in scripts/bench_report.py) continue;; esac; \
	    echo "== pass $$p: $$f $(BENCH_ARGS)"; nice -n 10 $(BIN)/python $$f $(BENCH_ARGS) || fail="$$fail $$f"; \
	  done; \
	  mkdir -p _build/bench/pass$$p; mv _build/bench/*.json _build/bench/pass$$p/ 2>/dev/null; \
	done; \
	$(BIN)/python scripts/bench_report.py || fail="$$fail scripts/bench_report.py"; \
	if [ -n "$$fail" ]; then echo "bench: failed:$$fail"; exit 1; fi

sensitivity:
	bash scripts/sensitivity.sh

# Re-resolve pyproject.toml + requirements.in for all platforms, keeping every current pin.
lock:
	@{ echo "# Exact, tested pins for every platform (environment markers), from pyproject.toml + requirements.in."; \
	  echo "# casadi==3.6.5: paper B tables reproduce bit for bit only with it. Regenerate: make lock; check: make check-platforms"; \
	  $(UV) pip compile -q pyproject.toml requirements.in $(LOCK) -c requirements.txt --no-header --annotation-style line; \
	} > requirements.txt.new && echo "wrote requirements.txt.new"

# Do the pins resolve (wheels only, fully pinned) on Linux x86-64/aarch64, macOS arm64, Windows x86-64, Python 3.11/3.12?
check-platforms:
	$(PYTHON) scripts/check_platforms.py --uv $(UV)

# Write the Colab install cell (repository url and branch from _config.yml) into every notebook.
colab-cells:
	$(PYTHON) scripts/add_colab_cell.py

# Snapshot of the installed venv (one platform, no markers); requirements.txt itself comes from make lock.
freeze: $(STAMP)
	$(BIN)/uv pip freeze --python $(BIN)/python --exclude-editable | grep -v '^uv==' > requirements.txt.new

clean:
	rm -rf _build .pytest_cache .hypothesis
	find . -name __pycache__ -prune -exec rm -rf {} +
