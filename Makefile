# Two commands set everything up on a fresh machine:
#   make derive   -- create .venv, install the package, run the pipeline (derive -> coefficients -> kernel C)
#   make test     -- run the test suite (installs what it needs first)
PYTHON  ?= python3
VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed-test
BSTAMP  := $(VENV)/.installed-bench
DIGITS  ?= 50

.PHONY: derive test bench figures pdf clean-cache env

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,balls]'
	touch $@

$(BSTAMP): $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,balls,bench]'
	touch $@

env: $(STAMP)

derive: $(STAMP)
	$(PY) -m derivation all --digits $(DIGITS) --prove
	$(PY) -m derivation derive --shear-free
	$(PY) -m codegen emit

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(BSTAMP)
	$(PY) -m bench

figures: $(STAMP)
	$(PY) -m dynamics figures --out figures

# optional: typeset the derivation document (needs pdflatex; not part of derive or test)
pdf:
	mkdir -p build
	for f in derivation derivation_shear_free; do \
	  pdflatex -interaction=nonstopmode -halt-on-error -output-directory=build generated/$$f.tex >/dev/null || exit 1; done
	@echo "build/derivation.pdf build/derivation_shear_free.pdf"

clean-cache:
	rm -rf generated/cache generated/lib
