#!/usr/bin/env bash
# Runs one simulated mission end to end as separate processes that talk only over DDS:
#   uavloc-field-sim --MAVLink/UDP--> uavloc-gateway-mavlink --DronePose-->   uavloc-localizer --PositionEstimate-->
#                    --lec/pty-----> uavloc-gateway-uwb -----RangeSample-->                     uavloc-dashboard
#   uavloc-survey --GroundTruth, MissionState--> (localizer: MissionState only; dashboard: both)
# The dashboard waits for the final estimates, prints the table and writes the report (when stdout
# is a terminal it shows its full-screen live view until then: q quits early); this script exits
# with the dashboard's status (0 only when every GD was localized). Used by `deploy/uavloc
# demo` and by the multi-process test. Ctrl-C stops every process it started.
#
# usage: pipeline.sh --bin DIR [--seed N] [--h METRES] [--speed X] [--report FILE] [--timeout S]
#                    [--domain N] [--port P] [--config FILE] [--workdir DIR] [--log-level L]
#                    [--drones N]   (N simulated drones split the area: drone I on MAVLink port P+I, its
#                                    own UWB pty and its own gateway pair, ids drone1..droneN)
#                    [--uwb-mode tlv|shell|auto]   (how the UWB gateway reads the simulated DWM1001;
#                                    default: the config's drone.uwb_mode, auto; tlv polls at 20 Hz x speed)
#                    [--csv FILE] [--svg FILE]   (the dashboard's CSV export and map picture, at the end)
#                    [--record FILE]   (uavloc-recorder writes every topic to FILE (.uavlog); stopped last)
#                    [--secure KEYS]   (DDS Security: every process authenticates with its kind's identity
#                                    from KEYS/bus, made there by deploy/security/uavloc-certs if missing)
set -euo pipefail

DRONES=1
UWB_MODE=""
BIN="" SEED=1 H="" SPEED=4 REPORT="" TIMEOUT=300 DOMAIN=0 PORT=14550 CONFIG="" WORKDIR="" LEVEL=info
usage() { sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
DASH_CSV="" DASH_SVG="" RECORD="" SECURE=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bin) BIN="$2"; shift 2 ;;
    --seed) SEED="$2"; shift 2 ;;
    --h) H="$2"; shift 2 ;;
    --speed) SPEED="$2"; shift 2 ;;
    --report) REPORT="$2"; shift 2 ;;
    --timeout) TIMEOUT="$2"; shift 2 ;;
    --domain) DOMAIN="$2"; shift 2 ;;
    --port) PORT="$2"; shift 2 ;;
    --config) CONFIG="$2"; shift 2 ;;
    --workdir) WORKDIR="$2"; shift 2 ;;
    --log-level) LEVEL="$2"; shift 2 ;;
    --csv) DASH_CSV="$2"; shift 2 ;;
    --svg) DASH_SVG="$2"; shift 2 ;;
    --drones) DRONES="$2"; shift 2 ;;
    --uwb-mode) UWB_MODE="$2"; shift 2 ;;
    --record) RECORD="$2"; shift 2 ;;
    --secure) SECURE="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "pipeline.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[ -n "$BIN" ] && [ -x "$BIN/uavloc-field-sim" ] || { echo "pipeline.sh: --bin DIR with the uavloc executables is required" >&2; exit 2; }
[[ "$DRONES" =~ ^[1-9][0-9]*$ ]] || { echo "pipeline.sh: --drones must be a positive integer" >&2; exit 2; }
[ -z "$UWB_MODE" ] || [[ "$UWB_MODE" =~ ^(tlv|shell|auto)$ ]] || { echo "pipeline.sh: --uwb-mode must be tlv, shell or auto" >&2; exit 2; }
[[ "$SEED" =~ ^[0-9]+$ ]] || { echo "pipeline.sh: --seed must be a non-negative integer" >&2; exit 2; }
[ -z "$H" ] || [[ "$H" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "pipeline.sh: --h must be a positive number of metres" >&2; exit 2; }
[ -n "${CYCLONEDDS_URI:-}" ] || export CYCLONEDDS_URI="file://$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/dds/loopback.xml"

if [ -n "$SECURE" ]; then
  [ -f "$SECURE/bus/governance.p7s" ] || "$(dirname "${BASH_SOURCE[0]}")/security/uavloc-certs" "$SECURE" >/dev/null
  export UAVLOC_SECURITY_DIR="$(cd "$SECURE/bus" && pwd)"
  echo "pipeline.sh: DDS Security from $UAVLOC_SECURITY_DIR" >&2
fi

WORKDIR="${WORKDIR:-$(mktemp -d /tmp/uavloc-run.XXXXXX)}"
mkdir -p "$WORKDIR"
REPORT="${REPORT:-$WORKDIR/report.json}"
UWB_GW=() UWB_SIM=()  # --uwb-mode: the gateway's protocol, and what the simulator waits for
[ -z "$UWB_MODE" ] || { UWB_GW=(--mode "$UWB_MODE"); UWB_SIM=(--uwb-mode "$UWB_MODE"); }
# TLV (or auto) polling at twice the simulated PANS rate in wall time: the simulator runs x SPEED.
[ "$UWB_MODE" = shell ] || UWB_GW+=(--poll-hz "$(awk -v s="$SPEED" 'BEGIN { r = 20 * s; print (r > 1000 ? 1000 : r) }')")
# The epoch clock expects the simulated PANS epochs at 10 Hz x SPEED in wall time.
UWB_GW+=(--epoch-hz "$(awk -v s="$SPEED" 'BEGIN { r = 10 * s; print (r > 1000 ? 1000 : r) }')")
UWB="$WORKDIR/uwb0"
COMMON=(--domain "$DOMAIN" --log-level "$LEVEL")
[ -n "$CONFIG" ] && COMMON+=(--config "$CONFIG")
ALT=()
[ -n "$H" ] && ALT=(--altitude "$H")

declare -A PIDS=()
start() {  # start NAME EXE ARGS...: in the background, output to $WORKDIR/NAME.log
  local name="$1"; shift
  "$@" >"$WORKDIR/$name.log" 2>&1 &
  PIDS[$name]=$!
}
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  local last=""  # the recorder stops last: it records every service's final ServiceHealth
  for name in "${!PIDS[@]}"; do
    if [ "$name" = recorder ]; then last=recorder; continue; fi
    kill -TERM "${PIDS[$name]}" 2>/dev/null || true
  done
  for pass in first last; do
    for _ in $(seq 50); do
      local alive=0
      for name in "${!PIDS[@]}"; do
        [ $pass = first ] && [ "$name" = "$last" ] && continue
        kill -0 "${PIDS[$name]}" 2>/dev/null && alive=1
      done
      [ $alive = 0 ] && break
      sleep 0.1
    done
    [ $pass = first ] && [ -n "$last" ] && kill -TERM "${PIDS[$last]}" 2>/dev/null || true
  done
  for name in "${!PIDS[@]}"; do
    if kill -0 "${PIDS[$name]}" 2>/dev/null; then
      echo "pipeline: $name did not stop on SIGTERM within 5 s, killing it" >&2
      kill -KILL "${PIDS[$name]}" 2>/dev/null || true
    fi
  done
  wait 2>/dev/null || true
  echo "pipeline: logs in $WORKDIR" >&2
  exit $rc
}
trap cleanup EXIT
trap 'echo; echo "pipeline: interrupted, stopping every process" >&2; exit 130' INT TERM

echo "pipeline: seed $SEED, speed x$SPEED${H:+, h = $H m}, DDS domain $DOMAIN on loopback, MAVLink udp port $PORT" >&2
[ -z "$RECORD" ] || start recorder "$BIN/uavloc-recorder" "${COMMON[@]}" --output "$RECORD" --overwrite
start survey "$BIN/uavloc-survey" "${COMMON[@]}" "${ALT[@]}"
start localizer "$BIN/uavloc-localizer" "${COMMON[@]}" --time-scale "$SPEED"
if [ "$DRONES" = 1 ]; then
start gateway-mavlink "$BIN/uavloc-gateway-mavlink" "${COMMON[@]}" --url "udpin://127.0.0.1:$PORT"
start gateway-uwb "$BIN/uavloc-gateway-uwb" "${COMMON[@]}" --device "$UWB" ${UWB_GW[@]+"${UWB_GW[@]}"}
start field-sim "$BIN/uavloc-field-sim" "${COMMON[@]}" "${ALT[@]}" --seed "$SEED" --speed "$SPEED" \
  --uwb-link "$UWB" --mavlink-url "udpout://127.0.0.1:$PORT" ${UWB_SIM[@]+"${UWB_SIM[@]}"}
else
  for ((i = 0; i < DRONES; i++)); do  # one field-sim and one gateway pair per drone
    id="drone$((i + 1))" port=$((PORT + i))
    start "gateway-mavlink-$id" "$BIN/uavloc-gateway-mavlink" "${COMMON[@]}" --url "udpin://127.0.0.1:$port" \
      --drone "$id" --sysid $((i + 1))
    start "gateway-uwb-$id" "$BIN/uavloc-gateway-uwb" "${COMMON[@]}" --device "$WORKDIR/uwb$i" --drone "$id" \
      ${UWB_GW[@]+"${UWB_GW[@]}"}
    start "field-sim-$id" "$BIN/uavloc-field-sim" "${COMMON[@]}" "${ALT[@]}" --seed "$SEED" --speed "$SPEED" \
      --uwb-link "$WORKDIR/uwb$i" --mavlink-url "udpout://127.0.0.1:$port" \
      --drones "$DRONES" --drone-index "$i" --drone "$id" ${UWB_SIM[@]+"${UWB_SIM[@]}"}
  done
fi

DASH_ARGS=(--until-complete --timeout "$TIMEOUT" --json "$REPORT")
if [ -n "$DASH_CSV" ]; then DASH_ARGS+=(--csv "$DASH_CSV"); fi
if [ -n "$DASH_SVG" ]; then DASH_ARGS+=(--svg "$DASH_SVG"); fi
if [ -t 1 ]; then
  # A terminal: the dashboard's full-screen live view until the final report is complete, then
  # the final table. Keys come from this script's stdin (a background job's stdin would be
  # /dev/null); its log goes to a file so that it does not scroll the screen.
  exec 3<&0
  "$BIN/uavloc-dashboard" "${COMMON[@]}" --live "${DASH_ARGS[@]}" <&3 2>"$WORKDIR/dashboard.log" &
else
  "$BIN/uavloc-dashboard" "${COMMON[@]}" "${DASH_ARGS[@]}" &
fi
DASH=$!
FAILED=0
# Watch the services while the dashboard waits: a process that dies early is reported at once
# instead of surfacing as a timeout minutes later.
while kill -0 $DASH 2>/dev/null; do
  for name in "${!PIDS[@]}"; do
    pid=${PIDS[$name]}
    if ! kill -0 "$pid" 2>/dev/null; then
      set +e; wait "$pid"; st=$?; set -e
      unset "PIDS[$name]"
      if [[ "$name" == field-sim* ]] && [ $st = 0 ]; then continue; fi  # the mission is over
      echo "pipeline: $name exited with status $st; last lines of $WORKDIR/$name.log:" >&2
      tail -n 15 "$WORKDIR/$name.log" >&2
      FAILED=1
      kill -TERM $DASH 2>/dev/null || true
    fi
  done
  sleep 0.5
done
set +e; wait $DASH; rc=$?; set -e
[ -f "$REPORT" ] && echo "pipeline: report written to $REPORT" >&2
[ -z "$RECORD" ] || echo "pipeline: recording in $RECORD (uavloc-replay --info $RECORD)" >&2
[ $FAILED = 0 ] || exit 1
exit $rc
