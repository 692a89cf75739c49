#!/usr/bin/env bash
# The Python package's test suite: a virtual environment (python/.venv) with the package built
# from this checkout (`pip install ./python`, maturin from PyPI) and pytest, then pytest on
# python/tests (real data from ../shared/data; the CLI from target/release). .ci/run calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --disable-pip-version-check pytest==8.3.4
.venv/bin/python -m pip install -q --disable-pip-version-check --force-reinstall --no-deps .
.venv/bin/python -m pip install -q --disable-pip-version-check numpy
cd tests && ../.venv/bin/python -m pytest -q -p no:cacheprovider . "$@"
