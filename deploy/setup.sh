#!/usr/bin/env bash
# Installs the Debian 12 packages engram builds and runs with. Idempotent: a
# no-op when everything is present. Needs root (or sudo) only when something
# is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libopencv-dev libeigen3-dev zlib1g-dev libyaml-cpp-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcpp-httplib-dev
  libssl-dev openssl iproute2 util-linux cyclonedds-dev cyclonedds-tools nlohmann-json3-dev chromium
  opencv-doc graphviz
)
# graphviz: renders the architecture picture (docs/architecture.svg) from engram-topology --dot.
# opencv-doc: its sample photographs are the walls of config/worlds/photos.yaml.
# libssl-dev, openssl: DDS Security (certificates checked before Fast DDS reads them; make-certs.sh).
# iproute2, util-linux: deploy/two-hosts.sh (network namespaces, unshare, nsenter).
# cyclonedds-dev, cyclonedds-tools: an independent DDS that the ROS 2 bridge is tested against.
# nlohmann-json3-dev: engram-web's JSON; chromium: the browser its test drives.
# clang: its libFuzzer builds tests/fuzz (tests/fuzz/run.sh; CI runs it).
if [ "${ENGRAM_FUZZ_TOOLS:-0}" = 1 ] || [ "${CI:-}" = true ]; then
  PACKAGES+=(clang libclang-rt-14-dev)  # the runtime (libFuzzer, ASan) is only a Recommends
fi
# Tools the benchmarks use for reference figures; optional for the tests.
if [ "${ENGRAM_BENCH_TOOLS:-0}" = 1 ]; then
  PACKAGES+=(stress-ng rt-tests python3)  # python3: tests/bench/e2e.sh adds up its JSON
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node.js (with npm) for the MCAP read-back test; Debian's, where none is installed.
command -v npm > /dev/null || { command -v node > /dev/null || missing+=(nodejs); missing+=(npm); }

# npm packages, pinned by their package-lock.json files: @mcap/core, the MCAP
# format's reference reader, reads engram-record's files back
# (tests/record); playwright-core drives chromium in the web test (tests/web).
npm_packages() {
  local root dir pkg
  root="$(cd "$(dirname "$0")/.." && pwd)"
  for pair in "tests/record:@mcap/core" "tests/web:playwright-core"; do
    dir="$root/${pair%%:*}" pkg=${pair#*:}
    [ -d "$dir/node_modules/$pkg" ] && continue
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error > /dev/null) ||
      echo "setup: npm ci in ${pair%%:*} failed: its test will be skipped" >&2
  done
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  npm_packages
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO=sudo; else
    echo "setup: need root to install: ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
npm_packages
echo "setup: done"
