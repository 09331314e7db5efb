# Two entry points for a fresh machine with python3 (3.11) and make:
#   make book   set up .venv, execute every chapter once, build the static HTML book (_build/html)
#   make test   the same set-up plus Debian's chromium, then lint, unit/physics tests and doctests,
#               every chapter executed once for both nbval and the -W book build, browser test
# Other targets: make lock (regenerate requirements.lock), make test-slow (whole books on other
# trials), make test-lowest (unit tests on the lowest versions pyproject.toml allows), make
# check-install (`pip install -e .` on a clean venv imports everything vaultlib imports),
# make notebooks, make data, make optimum, make clean.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# chapters executed at once, and pytest-xdist workers: one per core
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
EXECUTED := _build/executed
LOWEST := _build/venv-lowest
# the extras installed at their lower bounds too (the header of requirements-lowest.lock names
# them, and tests/test_dependencies.py reads them from there)
LOWEST_EXTRAS := book test formats parallel
BARE := _build/venv-bare
# where tests/browser/conftest.py looks for Debian's chromium
CHROMIUM := /usr/bin/chromium
# the lock targets the Python of CI (3.11); every file of every version is hashed
UV_COMPILE = $(BIN)/uv pip compile --quiet --generate-hashes --python-version 3.11 \
	--custom-compile-command "make lock"

.PHONY: book test lint unit execute nbval browser browser-built chromium clean data notebooks lock \
	test-slow test-lowest check-install test-arith optimum

# The environment, from the lock only: every package at its locked version, checked against its
# hashes (uv, itself installed from the lock by pip, does the installing: about 5 s instead of
# pip's 80 s), then vaultlib editable without dependencies and the python3 kernel.
$(STAMP): requirements.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	awk '/^uv==/{p=1; print; next} p && /^[^ ]/{exit} p' requirements.lock > $(VENV)/uv.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes \
		--no-deps -r $(VENV)/uv.lock
	$(BIN)/uv pip install --quiet --python $(BIN)/python --require-hashes -r requirements.lock
	$(BIN)/uv pip install --quiet --python $(BIN)/python --no-deps --no-build-isolation -e .
	$(BIN)/python -Xfrozen_modules=off -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# Regenerate requirements.lock after changing a dependency in pyproject.toml or
# requirements.txt (versions already locked stay unless they must move; UPGRADE=1 takes the
# newest allowed versions of everything), and requirements-lowest.lock, the lowest versions
# pyproject.toml allows (its direct dependencies at their lower bounds).
lock: $(STAMP)
	$(UV_COMPILE) $(if $(UPGRADE),--upgrade) --no-emit-package vaultlib \
		-o requirements.lock requirements.txt
	$(BIN)/uv pip compile --quiet --generate-hashes --python-version 3.11 \
		--resolution lowest-direct $(LOWEST_EXTRAS:%=--extra %) \
		-o requirements-lowest.lock pyproject.toml
	@echo "Locked: the next make reinstalls $(VENV) from the new lock (its stamp follows it)."

# Execute every chapter once (JOBS at a time) into a fresh $(EXECUTED): the book build renders
# these outputs and nbval compares them (tools/execute_chapters.py).
execute: $(STAMP)
	$(BIN)/python tools/execute_chapters.py --jobs $(JOBS) --out $(EXECUTED)

book: execute
	rm -rf _build/html _build/jupyter_execute _build/.doctrees
	VAULTBOOK_EXECUTED=$(EXECUTED)/cache \
		$(BIN)/jupyter-book build . --path-output . -W -n --keep-going
	@echo "Book built: $(CURDIR)/_build/html/index.html"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports --no-cache

# (make test runs them niced: they wait for the cores the chapters, the book build and the
# browser test need, which come one after the other and take longer)
unit: $(STAMP)
	$(UNIT_NICE) $(BIN)/pytest -q -n $(JOBS) -m "not slow" tests --ignore=tests/browser
	$(UNIT_NICE) $(BIN)/pytest -q --doctest-modules vaultlib

# The tests marked slow (tests/conftest.py): whole books built on other trial directories with
# `vaultbook book`, minutes each; .ci/run runs them after make test.
test-slow: $(STAMP)
	$(BIN)/pytest -q -n $(JOBS) -m slow tests --ignore=tests/browser || test $$? = 5  # 5: none

# nbval with the sanitizer, on the outputs of this run's single execution; numbers compared at
# the tolerances of book/execution.md (tools/nbval_numbers.py), everything else exactly
NBVAL = PYTHONPATH=tools $(BIN)/pytest -q -p nbval_executed --nbval --nbval-current-env \
	--nbval-sanitize-with tests/nbval_sanitize.cfg
nbval: execute
	$(NBVAL) --nbval-executed $(EXECUTED) notebooks/

# Other arithmetic, as on a computer with another processor: NumPy's SIMD dispatch limited to
# its baseline (tools/other_arithmetic.py checks that this really moves the last bits here, and
# fails if it does not), then every chapter executed and compared with its stored outputs by
# nbval at the same tolerances, and the unit tests.
ARITH := _build/executed-arith
test-arith: $(STAMP)
	disabled="$$($(BIN)/python tools/other_arithmetic.py)" && \
	export NPY_DISABLE_CPU_FEATURES="$$disabled" && \
	echo "other arithmetic: NPY_DISABLE_CPU_FEATURES=\"$$disabled\"" && \
	$(BIN)/python tools/execute_chapters.py --jobs $(JOBS) --out $(ARITH) && \
	$(NBVAL) --nbval-executed $(ARITH) notebooks/ && \
	$(BIN)/pytest -q -n $(JOBS) -m "not slow" tests --ignore=tests/browser

# (built first when missing, here rather than by both pytest-xdist workers at once)
BROWSER_TEST = $(BIN)/pytest -q -n $(JOBS) tests/browser
browser: $(STAMP) chromium _build/html/index.html
	$(BROWSER_TEST)

# make test's browser test: on the book this run builds, starting as soon as it is built
browser-built: $(STAMP) chromium book
	$(BROWSER_TEST)

_build/html/index.html:
	$(MAKE) --no-print-directory book

# The browser test drives Debian's chromium: installed with apt-get when this runs as root or
# with password-less sudo; otherwise one line says what to run.
chromium:
	@test -x $(CHROMIUM) && exit 0; \
	if [ "$$(id -u)" = 0 ]; then sudo=; elif sudo -n true 2>/dev/null; then sudo="sudo -n"; \
	else echo "make test: the browser test needs Debian's chromium; run: sudo apt-get install -y chromium" >&2; \
		exit 1; fi; \
	echo "installing Debian's chromium for the browser test (apt-get)"; \
	$$sudo apt-get update -qq && \
	$$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null

# The checks, two at a time (make -j2): the chapters execute while lint and the unit tests run,
# then nbval and the -W book build use that execution, and the browser test starts on the book
# as soon as it is built (while the unit tests may still run). The unit tests run niced
# (nice -n 10): the chapters, the build and the browser test form the longer chain, so they get
# the cores first and the unit tests fill the time in between.
test: $(STAMP) chromium
	$(MAKE) --no-print-directory -j2 --output-sync=line nbval lint unit browser-built \
		UNIT_NICE="nice -n 10"

# The lowest versions pyproject.toml allows, in a venv of their own: the unit tests and
# doctests (not the chapters' stored outputs or the book, which the lock pins). Two tests
# compare with files made by the locked versions, exactly, and run in `make test` only: the
# bit-identical regeneration of the synthetic trials (last digits of floating point differ
# between numpy/scipy releases) and the tutorial's figure (matplotlib's pixels differ).
test-lowest: $(STAMP)
	rm -rf $(LOWEST) && $(PYTHON) -m venv $(LOWEST)
	$(BIN)/uv pip install --quiet --python $(LOWEST)/bin/python --require-hashes \
		-r requirements-lowest.lock
	$(BIN)/uv pip install --quiet --python $(LOWEST)/bin/python --no-deps --no-build-isolation -e .
	$(LOWEST)/bin/python -Xfrozen_modules=off -m ipykernel install --sys-prefix --name python3 >/dev/null
	$(LOWEST)/bin/python -m pytest -q -p no:cacheprovider -n $(JOBS) -m "not slow" tests \
		--ignore=tests/browser \
		--deselect tests/synthetic/test_build.py::test_regeneration_is_bit_identical \
		--deselect tests/test_own_data.py::test_the_tutorial_commands_print_what_the_page_shows
	$(LOWEST)/bin/python -m pytest -q -p no:cacheprovider --doctest-modules vaultlib

# `pip install -e .` alone, on a clean venv, installs everything vaultlib imports
check-install: $(STAMP)
	rm -rf $(BARE) && $(PYTHON) -m venv $(BARE)
	$(BARE)/bin/python -m pip install --quiet --disable-pip-version-check -e .
	$(BARE)/bin/python tools/check_imports.py

data: $(STAMP)
	$(BIN)/python -m vaultlib.synthetic

# The book's optimum of the thesis's problem (data/optimum/, vaultlib.optimize.stored): one point
# of a flat optimal set, fixed for every machine; rewrite it when the objective or its bounds
# change (the chapters then fail, naming this command).
optimum: $(STAMP)
	$(BIN)/python -m vaultlib.optimize.stored

clean:
	rm -rf _build .jupyter_cache

# make notebooks [NB="notebooks/NN_name.md ..."]: execute the MyST-markdown chapters and write
# their .ipynb twins (nbval's reference; deterministic cell ids, volatile metadata stripped)
notebooks: $(STAMP)
	$(BIN)/python tools/refresh_notebooks.py $(NB)
