#!/usr/bin/env bash
# The Python package's checks, as on a fresh machine: a new venv, one `pip install` of the
# repository path (maturin builds the extension from the workspace, in release), then the
# pytest suite, which compares results with the `atv` binary's ($ATV_BIN or the workspace's
# debug build). pandas is installed to test to_pandas(); matplotlib is not (the Figure 13
# example's test skips without it).
set -euo pipefail
cd "$(dirname "$0")/.."

venv="$(mktemp -d)/venv"
trap 'rm -rf "$(dirname "$venv")"' EXIT
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet ./python pytest pandas
# From outside the source tree, so that `import atv` is the installed package.
cd python/tests
"$venv/bin/python" -m pytest -q -p no:cacheprovider .
