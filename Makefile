# The developer's loop (README "Developing"). Run inside a virtualenv that
# has the test extra:  python3 -m pip install -e ".[test]" -C build-args="--profile fast"
#
#   make dev        rebuild the extension after a Rust change (fast profile, seconds when warm)
#   make fast       dev + the fast tier of the tests (Rust and Python): the inner loop
#   make test       everything the README's test command runs (all tiers)
#   make lint       rustfmt, clippy, ruff, mypy, stubtest (what .ci/run checks after the tests)
#
# The fast tier leaves out the tests marked slow (pytest -m slow; Rust
# #[ignore = "slow: …"]): browser, fault and kill, per-kernel subprocesses,
# full-count fuzzing, golden values, the SciPy reference's self-check,
# animations. `make test` and .ci/run run them all.

PYTHON ?= python3
PROFILE ?= fast
CARGO_TEST = cargo test --profile $(PROFILE) --workspace --tests

.PHONY: dev fast fast-rust fast-py test test-rust test-py lint

dev:
	$(PYTHON) -m maturin develop --profile $(PROFILE)

fast: dev fast-rust fast-py

fast-rust:
	$(CARGO_TEST)

fast-py:
	$(PYTHON) -m pytest -q -m "not slow"

test: dev test-rust test-py

test-rust:
	$(CARGO_TEST) -- --include-ignored

test-py:
	$(PYTHON) -m pytest -q

lint:
	cargo fmt --all -- --check
	cargo clippy --profile $(PROFILE) --workspace --all-targets -- -D warnings
	$(PYTHON) -m ruff check .
	$(PYTHON) -m ruff format --check .
	$(PYTHON) -m mypy
	cd "$$(mktemp -d)" && $(PYTHON) -m mypy.stubtest islider_rs._core
