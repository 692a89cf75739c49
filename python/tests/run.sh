#!/usr/bin/env bash
# The Python package's test suite: a virtual environment (python/.venv) with the package built
# from this checkout (`pip install ./python`, maturin from PyPI), pytest, numpy and safetensors
# (which reads model files without placekit in one test), then pytest on
# python/tests (real data from ../shared/data; the CLI from target/release). .ci/run calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/python -m pip install -q --disable-pip-version-check pytest==8.3.4
.venv/bin/python -m pip install -q --disable-pip-version-check --force-reinstall --no-deps .
.venv/bin/python -m pip install -q --disable-pip-version-check numpy safetensors==0.7.0
cd tests && ../.venv/bin/python -m pytest -q -p no:cacheprovider . "$@"
