# The developer's loop (README "Developing"). Run inside a virtualenv that
# has the test extra:  python3 -m pip install -e ".[test]" -C build-args="--profile fast"
#
#   make dev        rebuild the extension after a Rust change (fast profile, seconds when warm)
#   make fast       dev, then the fast tier of the tests (Rust and Python): the inner loop
#   make test       dev, then every tier (what the README's test command runs)
#   make lint       rustfmt, clippy, ruff, mypy, stubtest (the checks .ci/run makes)
#
# The fast tier leaves out the tests marked slow (SLOW in tests/conftest.py):
# browser, fault and kill, per-kernel subprocesses, golden values, the SciPy
# reference's self-check, animations and every test over ~2 s; the fuzz
# properties run 25 examples each. `make test` and .ci/run run them all.
# The steps of a target run in order (the tests need the rebuilt extension).

PYTHON ?= python3
PROFILE ?= fast
CARGO_TEST = cargo test --profile $(PROFILE) --workspace --tests

.PHONY: dev fast test lint

dev:
	$(PYTHON) -m maturin develop --profile $(PROFILE)

fast:
	$(PYTHON) -m maturin develop --profile $(PROFILE)
	$(CARGO_TEST)
	$(PYTHON) -m pytest -q -m "not slow"

test:
	$(PYTHON) -m maturin develop --profile $(PROFILE)
	$(CARGO_TEST) -- --include-ignored
	$(PYTHON) -m pytest -q

lint:
	cargo fmt --all -- --check
	cargo clippy --profile $(PROFILE) --workspace --all-targets -- -D warnings
	$(PYTHON) -m ruff check .
	$(PYTHON) -m ruff format --check .
	$(PYTHON) -m mypy
	py="$$(command -v $(PYTHON))" && cd "$$(mktemp -d)" && "$$py" -m mypy.stubtest islider_rs._core
