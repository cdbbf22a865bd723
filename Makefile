# Two commands set everything up on a fresh machine:
#   make derive   -- create .venv, install the package, run the main job
#                    (derive -> coefficients, proven -> kernel C, compiled), then report whether
#                    it reproduced the committed generated/ files
#   make test     -- run the test suite (installs what it needs first)
# and, for the speed and accuracy targets (about ten minutes of both cores):
#   make bench            -- every benchmark (bench/); tables in build/bench/ (git-ignored)
#   make bench RECORD=1   -- the same into the tracked bench/results/, from which the
#                            performance table of docs/RESULTS.md is made
#                            (`python -m bench readme-table --write`; the whole page:
#                            `python -m docs.results --write`)
#   make docs             -- the API reference from the docstrings (Sphinx), into build/docs/
#   (`python -m bench --smoke` runs every benchmark on its smallest sizes: tests/project/test_bench_smoke.py)
PYTHON  ?= python3
VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed-test
BSTAMP  := $(VENV)/.installed-bench
DSTAMP  := $(VENV)/.installed-docs
DIGITS  ?= 50
# the next order's coefficients: their cost is the size of their trees, not the precision
# (about a minute at any digits), and dynamics needs double precision: 20 verified digits
DIGITS2 ?= 20

.PHONY: derive test bench figures pdf docs clean-cache env

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	@# the build backend's only warning is a tip that folders named like the packages take
	@# precedence on import: here they are the packages (editable install), so it is silenced
	PYTHONWARNINGS=ignore $(PY) -m pip install --quiet -e '.[test]'
	touch $@

$(BSTAMP): $(STAMP)
	PYTHONWARNINGS=ignore $(PY) -m pip install --quiet -e '.[test,bench]'
	touch $@

$(DSTAMP): $(STAMP)
	PYTHONWARNINGS=ignore $(PY) -m pip install --quiet -e '.[test,docs]'
	touch $@

env: $(STAMP)

# The main job: the only writer of the tracked generated/ files.
derive: $(STAMP)
	$(PY) -m derivation derive
	$(PY) -m derivation derive --shear-free
	$(PY) -m derivation derive --scenario oscillatory-shear
	$(PY) -m derivation derive --scenario distributed-load
	$(PY) -m derivation derive --order 2
	$(PY) -m numerics coefficients --digits $(DIGITS) --prove --main-job
	$(PY) -m numerics coefficients --scenario oscillatory-shear --digits $(DIGITS) --prove --main-job
	$(PY) -m numerics coefficients --scenario distributed-load --digits $(DIGITS) --prove --main-job
	$(PY) -m numerics coefficients --order 2 --digits $(DIGITS2) --main-job
	$(PY) -m codegen emit --build
	@if git diff --quiet -- generated 2>/dev/null; then \
	  echo "make derive: reproduced the committed generated/ files byte for byte"; \
	else echo "make derive: generated/ differs from the commit:"; git diff --stat -- generated; fi

# both cores: the fresh-clone test (tests/project/test_readme_requests.py, about a minute of
# subprocesses) runs beside the rest. The suite runs every benchmark's smoke run (JiTCODE
# included) and builds the API reference, so it installs the bench and docs extras too.
test: $(BSTAMP) $(DSTAMP)
	$(PY) -m pytest -q -n 2

bench: $(BSTAMP)
	$(PY) -m bench $(if $(filter 1,$(RECORD)),--record)

# the API reference from the docstrings (Sphinx autodoc, warnings are errors; HTML in
# build/docs/), then the examples of its "from Python" sections run by Sphinx's doctest builder
# (on the same parsed pages: build/docs-doctrees/)
docs: $(DSTAMP)
	$(PY) -m sphinx -q -W --keep-going -b html -d build/docs-doctrees docs/api build/docs
	$(PY) -m sphinx -q -W --keep-going -b doctest -d build/docs-doctrees docs/api build/docs-doctest
	@echo "build/docs/index.html"

figures: $(STAMP)
	$(PY) -m dynamics figures --out-dir figures
	$(PY) -m fullmodel figures --out-dir figures

# optional: typeset the derivation document (needs pdflatex; not part of derive or test)
pdf:
	mkdir -p build
	for f in derivation derivation_shear_free; do \
	  pdflatex -interaction=nonstopmode -halt-on-error -output-directory=build generated/$$f.tex >/dev/null || exit 1; done
	@echo "build/derivation.pdf build/derivation_shear_free.pdf"

clean-cache:
	rm -rf generated/cache generated/lib
