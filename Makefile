# Two entry points for a fresh machine with python3 (3.11) and make:
#   make book   execute every chapter and build the static HTML book into _build/html
#   make test   lint, unit/physics tests, doctests, nbval on the chapters, browser test
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: book test lint unit nbval browser clean data notebooks

$(STAMP): requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

book: $(STAMP)
	rm -rf _build/html _build/jupyter_execute _build/.doctrees
	$(BIN)/jupyter-book build . --path-output . -W -n --keep-going
	@echo "Book built: $(CURDIR)/_build/html/index.html"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports --no-cache

unit: $(STAMP)
	$(BIN)/pytest -q tests --ignore=tests/browser
	$(BIN)/pytest -q --doctest-modules vaultlib

nbval: $(STAMP)
	$(BIN)/pytest -q --nbval --nbval-current-env --nbval-sanitize-with tests/nbval_sanitize.cfg notebooks/

browser: $(STAMP)
	$(BIN)/pytest -q tests/browser

test: lint unit nbval browser

data: $(STAMP)
	$(BIN)/python -m vaultlib.synthetic

clean:
	rm -rf _build .jupyter_cache

# make notebooks [NB="notebooks/NN_name.md ..."]: execute the MyST-markdown chapters and write
# their .ipynb twins (nbval's reference; deterministic cell ids, volatile metadata stripped)
notebooks: $(STAMP)
	$(BIN)/python tools/refresh_notebooks.py $(NB)
