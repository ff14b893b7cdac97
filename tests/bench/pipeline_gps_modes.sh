#!/usr/bin/env bash
# The mismatch suite's GPS modes through the real pipeline (issue 12): for each mode and seed, one
# `deploy/pipeline.sh` mission (separate processes over DDS, loopback only) with the station config
# plus `simulation { noise: MODE ground_dwell_s: D }`, then per mode robust's, lsq's and omni's mean
# error over every GD and seed and the share of robust's and lsq's estimates inside their 95 %
# region (e^T cov^-1 e <= 5.991). Prints figures; not a test (a mission is ~1 min of wall time).
#
# usage: tests/bench/pipeline_gps_modes.sh [--bin DIR] [--config FILE] [--modes a,b,..] [--seeds A-B]
#                                          [--h METRES] [--dwell S] [--workdir DIR]
#   defaults: build/bin, deploy/config/paper-testbed.pbtxt, paper,white,random_walk,steps,mixture,
#   seeds 1-2, h 20, 10 s on the ground before takeoff and after landing.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="$ROOT/build/bin" CONFIG="$ROOT/deploy/config/paper-testbed.pbtxt"
MODES="paper,white,random_walk,steps,mixture" SEEDS="1-2" H=20 DWELL=10 WORKDIR=""
usage() { sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) BIN="$2"; shift 2 ;;
    --config) CONFIG="$2"; shift 2 ;;
    --modes) MODES="$2"; shift 2 ;;
    --seeds) SEEDS="$2"; shift 2 ;;
    --h) H="$2"; shift 2 ;;
    --dwell) DWELL="$2"; shift 2 ;;
    --workdir) WORKDIR="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "pipeline_gps_modes: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ "$SEEDS" =~ ^([0-9]+)-([0-9]+)$ ]] || { echo "pipeline_gps_modes: --seeds A-B, got '$SEEDS'" >&2; exit 2; }
FIRST="${BASH_REMATCH[1]}" LAST="${BASH_REMATCH[2]}"
[ -f "$CONFIG" ] || { echo "pipeline_gps_modes: no config '$CONFIG'" >&2; exit 2; }
[ -x "$BIN/uavloc-localizer" ] || { echo "pipeline_gps_modes: no executables in '$BIN' (deploy/uavloc build)" >&2; exit 2; }
[ -n "$WORKDIR" ] || WORKDIR="$(mktemp -d /tmp/uavloc-gps-modes.XXXXXX)"
mkdir -p "$WORKDIR"
export CYCLONEDDS_URI="file://$ROOT/deploy/dds/loopback.xml"

IFS=, read -ra MODE_LIST <<< "$MODES"
for mode in "${MODE_LIST[@]}"; do
  upper="$(echo "$mode" | tr '[:lower:]' '[:upper:]')"
  cfg="$WORKDIR/$mode.pbtxt"
  { cat "$CONFIG"; echo "simulation { noise: $upper ground_dwell_s: $DWELL }"; } > "$cfg"
  for seed in $(seq "$FIRST" "$LAST"); do
    echo "pipeline_gps_modes: $mode seed $seed h $H ..." >&2
    "$ROOT/deploy/pipeline.sh" --bin "$BIN" --config "$cfg" --seed "$seed" --h "$H" \
      --report "$WORKDIR/$mode-$seed.json" > "$WORKDIR/$mode-$seed.log" 2>&1 ||
      echo "pipeline_gps_modes: $mode seed $seed exited $? (log $WORKDIR/$mode-$seed.log)" >&2
  done
done

python3 - "$WORKDIR" "$MODES" "$FIRST" "$LAST" "$H" <<'EOF'
import json, os, sys
work, modes, first, last, h = sys.argv[1], sys.argv[2].split(","), int(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
print(f"real pipeline, h = {h} m, seeds {first}-{last}: mean error (m) over every GD and seed; "
      "region held = share inside its 95 % region")
print(f"{'mode':<12} {'n':>4} {'robust':>7} {'lsq':>7} {'omni':>7} {'rob/omni':>8} {'rob/lsq':>7} "
      f"{'robust held':>11} {'lsq held':>9}")
for mode in modes:
    err = {a: [] for a in ("robust", "lsq", "omni")}
    held = {a: [] for a in ("robust", "lsq")}
    for seed in range(first, last + 1):
        path = os.path.join(work, f"{mode}-{seed}.json")
        if not os.path.exists(path):
            continue
        for gd in json.load(open(path))["gds"]:
            t = gd["truth"]
            for a in err:
                e = gd["estimates"].get(a)
                if not e or e.get("status") != "final" or e.get("error_m") is None:
                    continue
                err[a].append(e["error_m"])
                if a in held and e.get("cov_xx_m2") is not None:
                    dx, dy = e["x_m"] - t["x_m"], e["y_m"] - t["y_m"]
                    xx, xy, yy = e["cov_xx_m2"], e["cov_xy_m2"], e["cov_yy_m2"]
                    det = xx * yy - xy * xy
                    m2 = (yy * dx * dx - 2 * xy * dx * dy + xx * dy * dy) / det if det > 0 else float("inf")
                    held[a].append(m2 <= 5.991)
    mean = {a: sum(v) / len(v) if v else float("nan") for a, v in err.items()}
    share = {a: 100.0 * sum(v) / len(v) if v else float("nan") for a, v in held.items()}
    print(f"{mode:<12} {len(err['robust']):>4} {mean['robust']:>7.3f} {mean['lsq']:>7.3f} {mean['omni']:>7.3f} "
          f"{mean['robust'] / mean['omni']:>8.2f} {mean['robust'] / mean['lsq']:>7.2f} "
          f"{share['robust']:>10.1f}% {share['lsq']:>8.1f}%")
EOF
echo "pipeline_gps_modes: reports and logs in $WORKDIR" >&2
