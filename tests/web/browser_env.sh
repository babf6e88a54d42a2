# Sourced by the browser tests: skips (77) without node, chromium or the
# npm package (deploy/setup.sh installs all three), and exports CHROMIUM.
command -v node > /dev/null || { echo "SKIP: node is not installed"; exit 77; }
export CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
[ -x "$CHROMIUM" ] || { echo "SKIP: $CHROMIUM is not installed (apt-get install chromium)"; exit 77; }
[ -d "$SRC/tests/web/node_modules/playwright-core" ] || { echo "SKIP: playwright-core not installed (deploy/setup.sh runs npm ci in tests/web)"; exit 77; }
