#!/usr/bin/env bash
# The browser test of `softfold serve`: installs Debian's chromium (if missing) and
# playwright-core (from the lock file; install.sh), builds the binary unless SOFTFOLD names one, starts the
# server on a free port and runs test.mjs against it. With UPDATE_SCREENSHOT=1 it also saves the
# page after its design of P as docs/serve.png, and after its design of two shapes as
# docs/serve-chains.png (the committed screenshots change only on request).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"

# BROWSER_INSTALLED=1: install.sh has run already (scripts/test.sh runs it while cargo builds).
[ "${BROWSER_INSTALLED:-}" = 1 ] || bash "$here/install.sh"
# SOFTFOLD names a binary already built (CI: the one `cargo test` built); otherwise a release build.
if [ -z "${SOFTFOLD:-}" ]; then
  (cd "$root" && cargo build --release --locked)
  SOFTFOLD="$root/target/release/softfold"
fi

log="$(mktemp)"
"$SOFTFOLD" serve --port 0 2>"$log" &
server=$!
trap 'kill "$server" 2>/dev/null || true; rm -f "$log"' EXIT
# The server says where it listens once it does.
url=""
for _ in $(seq 100); do
  url="$(grep -o 'http://[0-9.:]*/' "$log" || true)"
  [ -n "$url" ] && break
  kill -0 "$server" 2>/dev/null || { cat "$log"; exit 1; }
  sleep 0.1
done
[ -n "$url" ] || { echo "softfold serve did not start"; cat "$log"; exit 1; }
node "$here/test.mjs" "$url" ${UPDATE_SCREENSHOT:+"$root/docs/serve.png"}
