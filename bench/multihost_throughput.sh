#!/usr/bin/env bash
# Scheduler throughput with 3 loopback "nodes" and trivial jobs, with and without CURVE.
#
#   bench/multihost_throughput.sh BIN [JOBS] [WORKERS_PER_NODE] [REPEATS]
#
# The scheduler binds 127.0.0.2; nodes 1..3 connect from 127.0.0.3..5 (Linux routes 127/8 to lo).
# Jobs are real DEM jobs of the `tiny` preset shrunk to ~0.2 s of CPU (18 particles, a short settle
# and penetration at the preset's plate speed, so the plate touches the bed and jobs do not blow up);
# the service runs them like any other job. For each mode the script submits a fresh sweep of JOBS distinct jobs to a fresh database and reports
#   jobs/s       = JOBS / (time from submit to the sweep's `done`)
#   per job      = wall time x workers / JOBS - the mean DEM wall time the workers report
#                  (scheduler + protocol + fit + SQLite overhead per job, per worker slot)
# Prints one line per run and the CURVE - plain difference per job.
set -euo pipefail
bin=${1:?usage: multihost_throughput.sh BIN [JOBS] [WORKERS_PER_NODE] [REPEATS]}
jobs=${2:-200}
per_node=${3:-1}
repeats=${4:-3}
bin=$(realpath "$bin")
work=$(mktemp -d /tmp/soilsweep-throughput-XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$work"' EXIT

free_port() { python3 -c "import socket; s=socket.socket(); s.bind(('$1',0)); print(s.getsockname()[1])"; }

# The sweep: JOBS static-friction values of a shrunk tiny bed.
sweep_file() {  # sweep_file NAME
  python3 - "$1" "$jobs" <<'EOF'
import sys
name, n = sys.argv[1], int(sys.argv[2])
vals = ", ".join('"%.5f"' % (0.3 + 0.4 * i / max(1, n - 1)) for i in range(n))
print(f'''name: "{name}"
base_preset: "tiny"
base {{
  bed {{ box_length_x_m: 0.1 box_length_y_m: 0.1 box_height_m: 0.12 top_layer_height_m: 0.05
        fill_height_m: 0.12 settle_max_time_s: 0.1 precompression_m: 0.005 }}
  bevameter {{ diameter_m: 0.04 duration_s: 0.2 setup_time_s: 0.1 save_interval_s: 0.005 }}
}}
axes {{ path: "material.static_friction" values: [{vals}] }}''')
EOF
}

"$bin" keygen "$work/scheduler" >/dev/null
mkdir -p "$work/allow"
for n in node1 node2 node3 client; do
  "$bin" keygen "$work/$n" >/dev/null
  cp "$work/$n.key" "$work/allow/"
done

run_once() {  # run_once MODE(plain|curve) TAG
  local mode=$1 tag=$2 wp cp db=$work/$2.db
  wp=$(free_port 127.0.0.2)
  cp=$(free_port 127.0.0.2)
  local sched_keys=() client_keys=()
  if [ "$mode" = curve ]; then
    sched_keys=(--curve-secret "$work/scheduler.key_secret" --curve-allow "$work/allow")
    client_keys=(--curve-secret "$work/client.key_secret" --curve-server-key "$work/scheduler.key")
  fi
  "$bin" scheduler --db "$db" --bind "tcp://127.0.0.2:$wp" --client-bind "tcp://127.0.0.2:$cp" \
    "${sched_keys[@]}" --log-level warn >"$work/$tag-scheduler.log" 2>&1 &
  local sched=$!
  until "$bin" health --timeout 1 --quiet --scheduler "tcp://127.0.0.2:$cp" "${client_keys[@]}" 2>/dev/null; do sleep 0.2; done
  local pids=() node ip k
  for node in 1 2 3; do
    ip=127.0.0.$((node + 2))
    for k in $(seq "$per_node"); do
      local wkeys=()
      [ "$mode" = curve ] && wkeys=(--curve-secret "$work/node$node.key_secret" --curve-server-key "$work/scheduler.key")
      "$bin" worker --connect "tcp://$ip:0;127.0.0.2:$wp" --threads 1 --id "node$node-$k" \
        --spool "$work/$tag-spool-$node-$k" "${wkeys[@]}" --log-level warn >"$work/$tag-worker-$node-$k.log" 2>&1 &
      pids+=($!)
    done
  done
  sweep_file "$tag" >"$work/$tag.textproto"
  sleep 1  # let the workers say hello
  local t0 t1
  t0=$(date +%s.%N)
  "$bin" submit "$work/$tag.textproto" --scheduler "tcp://127.0.0.2:$cp" "${client_keys[@]}" >/dev/null
  "$bin" status --watch --interval 0.2 --scheduler "tcp://127.0.0.2:$cp" "${client_keys[@]}" >/dev/null
  t1=$(date +%s.%N)
  kill -TERM "${pids[@]}" 2>/dev/null || true
  kill -TERM "$sched" 2>/dev/null || true
  wait "$sched" 2>/dev/null || true
  local done_jobs mean_wall
  done_jobs=$(sqlite3 "$db" "SELECT count(*) FROM results")
  mean_wall=$(sqlite3 "$db" "SELECT avg(wall_s) FROM results")
  python3 - "$mode" "$jobs" "$done_jobs" "$t0" "$t1" "$mean_wall" "$((3 * per_node))" <<'EOF'
import sys
mode, n, done, t0, t1, wall, workers = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5]), float(sys.argv[6]), int(sys.argv[7])
el = t1 - t0
per_job = el * workers / n - wall
print(f"{mode:5s} jobs={n} stored={done} workers={workers} elapsed={el:.2f}s  {n/el:.1f} jobs/s  "
      f"mean DEM wall={wall*1e3:.1f} ms  overhead/job/slot={per_job*1e3:.1f} ms")
EOF
}

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
for r in $(seq "$repeats"); do
  run_once plain "plain$r"
  run_once curve "curve$r"
done
