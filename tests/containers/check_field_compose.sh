#!/usr/bin/env bash
# The real field station's compose files (drone.yml, station.yml) load in the installed
# docker-compose, with and without a site config, and a missing mandatory variable is refused with
# its message. Exit 77 (skipped) without docker-compose.
set -euo pipefail
dir="$1"
command -v docker-compose >/dev/null || { echo "docker-compose not installed: skipped"; exit 77; }
export UAVLOC_DDS_NET=192.168.10.0 UAVLOC_DRONE_HOST=192.168.10.2 UAVLOC_STATION_HOST=192.168.10.3
export UAVLOC_KEYS=/tmp/uavloc-keys
for f in drone station; do
  docker-compose -f "$dir/$f.yml" config >/dev/null || { echo "FAIL: $f.yml does not load"; exit 1; }
  out="$(UAVLOC_CONFIG=/tmp/site.pbtxt docker-compose -f "$dir/$f.yml" config)" ||
    { echo "FAIL: $f.yml does not load with UAVLOC_CONFIG"; exit 1; }
  grep -q '/tmp/site.pbtxt:/etc/uavloc/site.pbtxt:ro' <<<"$out" ||
    { echo "FAIL: $f.yml does not mount UAVLOC_CONFIG"; exit 1; }
  grep -q 'UAVLOC_SECURITY_DIR: /etc/uavloc/security' <<<"$out" || { echo "FAIL: $f.yml is not secured"; exit 1; }
  grep -q '/tmp/uavloc-keys/bus/governance.p7s:/etc/uavloc/security/governance.p7s:ro' <<<"$out" ||
    { echo "FAIL: $f.yml does not mount the keys read-only"; exit 1; }
  if grep -q '/tmp/uavloc-keys/ca' <<<"$out"; then echo "FAIL: $f.yml mounts the CA keys"; exit 1; fi
  echo "$f.yml loads, secured"
done
if err="$(env -u UAVLOC_DDS_NET docker-compose -f "$dir/station.yml" config 2>&1)"; then
  echo "FAIL: station.yml accepted a missing UAVLOC_DDS_NET"; exit 1
fi
grep -q "set UAVLOC_DDS_NET" <<<"$err" || { echo "FAIL: no helpful message: $err"; exit 1; }
echo "a missing UAVLOC_DDS_NET is refused: ok"
for f in drone station sim; do
  if err="$(env -u UAVLOC_KEYS docker-compose -f "$dir/$f.yml" config 2>&1)"; then
    echo "FAIL: $f.yml accepted a missing UAVLOC_KEYS (it must not run unsecured)"; exit 1
  fi
  grep -q "set UAVLOC_KEYS" <<<"$err" || { echo "FAIL: no helpful message for UAVLOC_KEYS: $err"; exit 1; }
done
echo "a missing UAVLOC_KEYS is refused: ok"
