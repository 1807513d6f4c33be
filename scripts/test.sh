#!/usr/bin/env bash
# Every test of the project, as CI runs it (.ci/run): the Rust suite, then the page of
# `softfold serve` in headless Chromium (tests/browser/run.sh installs Debian's chromium and the
# npm packages it needs when they are missing).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --locked
# The browser test uses the binary the suite above built.
SOFTFOLD="$PWD/target/debug/softfold" bash tests/browser/run.sh
