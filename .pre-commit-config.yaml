# The checks CI runs (.ci/run, tests/test_lint.py, tests/test_duplicates.py), as local
# hooks on the project's venv tools (pinned in the test extra), so no hook repository
# needs downloading: `pip install -e ".[dev]" && pre-commit install`.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check --force-exclude
        language: system
        types: [python]
      - id: lint-known
        name: ruff and mypy known lists (tools/lint_known.py)
        entry: python tools/lint_known.py
        language: system
        pass_filenames: false
        types: [python]
      - id: duplicates
        name: identical duplicate runs (tests/test_duplicates.py)
        entry: python -m pytest -q -p no:cacheprovider tests/test_duplicates.py
        language: system
        pass_filenames: false
        types: [python]
