#!/usr/bin/env bash
# Every test of the project, as CI runs it (.ci/run): the Rust suite, then the page of
# `softfold serve` in headless Chromium (tests/browser/run.sh installs Debian's chromium and the
# npm packages it needs when they are missing), then the Python package in a fresh virtualenv
# (python/tests/run.sh: pip fetches maturin and the test dependencies).
set -euo pipefail
cd "$(dirname "$0")/.."
# The browser test's downloads (Debian's chromium, npm packages) run while cargo builds.
installs="$(mktemp)"
bash tests/browser/install.sh >"$installs" 2>&1 &
installing=$!
cargo test --locked
wait "$installing" || { cat "$installs"; exit 1; }
rm -f "$installs"
# The browser test uses the binary the suite above built.
SOFTFOLD="$PWD/target/debug/softfold" BROWSER_INSTALLED=1 bash tests/browser/run.sh
# The Python package reuses the dev-profile build above and compares with its binary.
SOFTFOLD="$PWD/target/debug/softfold" bash python/tests/run.sh
