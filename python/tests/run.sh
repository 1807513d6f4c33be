#!/usr/bin/env bash
# The Python package's tests, as CI runs them (scripts/test.sh): a fresh virtualenv, `pip install`
# of the package (its extension built with cargo's dev profile, so that it reuses what
# `cargo test` built in target/) and the test dependencies, then pytest and the example in
# docs/examples. SOFTFOLD names the CLI binary the tests compare with.
set -euo pipefail
cd "$(dirname "$0")/../.."
started=$SECONDS
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
py="$work/venv/bin/python"
MATURIN_PEP517_ARGS="--profile dev --locked" "$py" -m pip install --quiet --disable-pip-version-check ".[test]"
installed=$SECONDS
export SOFTFOLD="${SOFTFOLD:-$PWD/target/debug/softfold}"
# Run from outside the checkout, so that `import softfold` is the installed package.
(cd "$work" && "$py" -m pytest -q -p no:cacheprovider "$OLDPWD/python/tests")
tested=$SECONDS
MPLBACKEND=Agg "$py" docs/examples/robustness_copies.py --out "$work/robustness_copies.png"
echo "python step: $((SECONDS - started)) s (install $((installed - started)) s, pytest $((tested - installed)) s, example $((SECONDS - tested)) s)"
