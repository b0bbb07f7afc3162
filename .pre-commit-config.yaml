# The checks .ci/run makes, before each commit: `pip install pre-commit`,
# then `pre-commit install` once.
repos:
  - repo: local
    hooks:
      - id: cargo-fmt
        name: cargo fmt
        entry: cargo fmt --all -- --check
        language: system
        types: [rust]
        pass_filenames: false
      - id: cargo-clippy
        name: cargo clippy
        entry: cargo clippy --profile fast --workspace --all-targets -- -D warnings
        language: system
        types: [rust]
        pass_filenames: false
      - id: ruff-check
        name: ruff check
        entry: python3 -m ruff check
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: python3 -m ruff format --check
        language: system
        types: [python]
      - id: mypy
        name: mypy (the package and tests/typing)
        entry: python3 -m mypy
        language: system
        types: [python]
        pass_filenames: false
      - id: stubtest
        name: stubs match the compiled core
        entry: bash -c 'cd "$(mktemp -d)" && python3 -m mypy.stubtest islider_rs._core'
        language: system
        files: \.(pyi|rs)$
        pass_filenames: false
