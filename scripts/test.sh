#!/usr/bin/env bash
# The project's test command (README "Run the tests"): installs the package with every
# extra, runs the CI tier of the validation suite (the two models must agree), then the
# unit and physics tests. pytest runs last so its summary closes the output.
set -euo pipefail
cd "$(dirname "$0")/.."
python -m pip install --quiet -e '.[all]'
hoist suite --tier ci --out reports/ci
python -m pytest
