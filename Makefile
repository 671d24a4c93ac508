# cbfkit-book: two commands do everything on a fresh clone (only python3 needed).
#   make book   -> .venv, install, execute every notebook, build _build/html (-W)
#   make book-student -> the same without the solutions to the exercises, _build/student/html
#   make test   -> .venv, install, unit tests + nbval over the committed notebooks
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
NBVAL  := --nbval --nbval-current-env --nbval-sanitize-with notebooks/sanitize.cfg --nbval-cell-timeout=600

.PHONY: book book-student test unit nbval lab clean freeze bench sensitivity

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

book: $(STAMP)
	rm -rf _build
	$(BIN)/jupyter-book build . -W --keep-going

# The same book without the solutions to the exercises (sphinx-exercise's hide_solutions),
# for students: _build/student/html. The configuration is _config.yml plus that option.
book-student: $(STAMP)
	rm -rf _build/student _build/student_config.yml
	$(BIN)/python scripts/student_config.py _build/student_config.yml
	$(BIN)/jupyter-book build . --config _build/student_config.yml --path-output _build/student -W --keep-going
	mv _build/student/_build/html _build/student/html

test: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider tests $(NBVAL) notebooks

unit: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider tests

nbval: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider $(NBVAL) notebooks

lab: $(STAMP)
	$(BIN)/jupyter lab notebooks

bench: $(STAMP)
	@for f in scripts/bench_*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

sensitivity:
	bash scripts/sensitivity.sh

freeze: $(STAMP)
	$(BIN)/uv pip freeze --python $(BIN)/python --exclude-editable | grep -v '^uv==' > requirements.txt.new

clean:
	rm -rf _build .pytest_cache .hypothesis
	find . -name __pycache__ -prune -exec rm -rf {} +
