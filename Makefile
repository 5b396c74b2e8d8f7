# btgen: every target sets itself up (virtualenv, pinned dependencies) and is idempotent.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-$(shell cat pyproject.toml | sha1sum | cut -c1-12)

.PHONY: test conformance bench sysdeps clean help

help:
	@echo "make conformance  validate the shipped example trees against their palettes (the main job)"
	@echo "make test         run the test suite"
	@echo "make bench        validation throughput beside BT.CPP's own parser, hostile-input timings"

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	@rm -f $(VENV)/.installed-* && touch $@

# xmllint is the real XML tool the XSD tests run; Debian's libxml2-utils ships it.
sysdeps:
	@command -v xmllint >/dev/null 2>&1 || { \
	  echo "installing libxml2-utils (xmllint)"; \
	  (apt-get update -qq && apt-get install -y -qq libxml2-utils >/dev/null) || \
	  { echo "error: xmllint is missing; install Debian's libxml2-utils" >&2; exit 1; }; }

test: $(STAMP) sysdeps
	$(BIN)/python -m pytest -q

conformance: $(STAMP)
	$(BIN)/btgen validate examples/trees/nav_door_fallback.xml examples/trees/nav_plan_and_recover.xml --palette mobile_base
	$(BIN)/btgen validate examples/trees/sort_cubes.xml examples/trees/stack_tower.xml --palette tabletop_manipulator

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_validate.py

clean:
	rm -rf $(VENV) .pytest_cache .hypothesis *.egg-info
