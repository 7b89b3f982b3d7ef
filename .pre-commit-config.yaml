# pre-commit install; the same ruff the project pins in its test extra
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check
        language: system
        types: [python]
      - id: pytest-fast
        name: fast tests
        entry: pytest -q -m "not slow" -x tests/test_layering.py tests/test_config.py
        language: system
        pass_filenames: false
