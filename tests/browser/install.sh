#!/usr/bin/env bash
# What the browser test needs besides the binary: Debian's chromium (if missing) and
# playwright-core (from the lock file). scripts/test.sh runs it while cargo builds.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v chromium >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium
fi
(cd "$here" && npm ci --no-audit --no-fund --loglevel=error)
