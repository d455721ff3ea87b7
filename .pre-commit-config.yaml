# The project's own checks before each commit: the same as `make lint` (pre-commit install).
# Local hooks run the tools pinned in .venv (make test sets it up), so versions never drift
# from CI's.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format --check
        language: system
        types: [python]
      - id: mypy
        name: mypy (strict)
        entry: .venv/bin/mypy service tests bench
        language: system
        pass_filenames: false
        types: [python]
      - id: import-contracts
        name: import contracts (lint-imports)
        entry: .venv/bin/lint-imports
        language: system
        pass_filenames: false
        types: [python]
      - id: hadolint
        name: hadolint
        entry: .venv/bin/hadolint
        language: system
        files: ^Dockerfile$
      - id: openapi-drift
        name: openapi/openapi.json is the app's
        entry: .venv/bin/pytest -q tests/test_openapi.py
        language: system
        pass_filenames: false
        files: ^(service/|openapi/)
