#!/usr/bin/env bash
# The cost of DDS Security on the uavloc bus: the same round-trip benchmark unsecured and secured
# (keys made for it in a temporary directory). Prints one line each. A benchmark, not a test.
#   tests/bench/secure_bus.sh [BUILD_DIR] [N]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${1:-$ROOT/build}" N="${2:-3000}"
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$ROOT/deploy/dds/loopback.xml}"
KEYS="$(mktemp -d /tmp/uavloc-bench-keys.XXXXXX)"
trap 'rm -rf "$KEYS"' EXIT
"$ROOT/deploy/security/uavloc-certs" "$KEYS" >/dev/null
"$BUILD/tests/bench/bench_secure_bus" --n "$N" --domain 73
"$BUILD/tests/bench/bench_secure_bus" --n "$N" --domain 74 --security "$KEYS/bus"
