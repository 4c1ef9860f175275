#!/usr/bin/env bash
# Scaling study (issue 8 item 5): time per sphere-step of the peer problem (bench/compare-peers.sh, case (a))
# for 20,000 to 200,000 spheres (the settled 20k tile repeated 1, 2, 5, 10 times along x), on 1 and 2
# threads, with the process's peak memory; about 2e7 sphere-steps per run, best of REPS (2).
# CPU-seconds of the timed loop are reported beside wall time: on a loaded shared machine they are the
# better measure of the cost (wall time includes the time the process waited for a core).
# Prints a markdown table and the 1 -> 2 thread efficiency. Environment: BUILD (build-perf), TILES, REPS,
# THREADS ("1 2"), KEEP=1 (append to the earlier results instead of starting afresh).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build-perf}
TILES=${TILES:-"1 2 5 10"}
REPS=${REPS:-2}
THREADS=${THREADS:-"1 2"}
WORK=$BUILD/scaling
mkdir -p "$WORK"
PB=$BUILD/bench/peer_bench
[ -x "$PB" ] || cmake --build "$BUILD" -j2 --target peer_bench >/dev/null
BED=$ROOT/data/shared/bench-peers/bed_20k.bench.data.gz
[ -f "$BED" ] || { [ -f "$WORK/bed.data" ] || "$PB" make --out "$WORK/bed.data" --threads 2; BED=$WORK/bed.data; }
echo "scaling: $(date -u +%FT%TZ), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)"
[ "${KEEP:-0}" = 1 ] || : >"$WORK/results.txt"
for rep in $(seq 1 "$REPS"); do
  for k in $TILES; do
    steps=$((1000 / k)); [ "$steps" -lt 100 ] && steps=100
    for t in $THREADS; do
      line=$(/usr/bin/time -f "maxrss_kb %M" "$PB" run --data "$BED" --tiles "$k" --threads "$t" --warm 50 --steps "$steps" 2>&1 | tr '\n' ' ')
      echo "$line load $(cut -d' ' -f1 /proc/loadavg)" >>"$WORK/results.txt"
    done
  done
done
awk '
  { for (i = 1; i < NF; ++i) v[$i] = $(i+1); n = v["spheres"]; t = v["threads"]; k = n SUBSEP t
    w = v["time_s"] / (n * v["steps"]); c = v["cpu_s"] / (n * v["steps"])
    if (!(k in bw) || w < bw[k]) bw[k] = w; if (!(k in bc) || c < bc[k]) bc[k] = c; rss[k] = v["maxrss_kb"]; ns[n] = 1 }
  END {
    print "| spheres | threads | wall ns/sphere-step | CPU ns/sphere-step | peak RSS MB | RSS bytes/sphere |"
    print "|---|---|---|---|---|---|"
    m = split("20000 40000 100000 200000", N, " ")
    for (a = 1; a <= m; ++a) for (t = 1; t <= 2; ++t) { k = N[a] SUBSEP t; if (k in bw)
      printf "| %d | %d | %.1f | %.1f | %.1f | %.0f |\n", N[a], t, 1e9 * bw[k], 1e9 * bc[k], rss[k] / 1024, rss[k] * 1024 / N[a] }
    for (a = 1; a <= m; ++a) { k1 = N[a] SUBSEP 1; k2 = N[a] SUBSEP 2; if ((k1 in bw) && (k2 in bw))
      printf "1 -> 2 thread efficiency at %d spheres: wall %.2f, CPU %.2f\n", N[a], bw[k1] / (2 * bw[k2]), bc[k1] / bc[k2] }
    k1 = 100000 SUBSEP 1; k2 = 200000 SUBSEP 1
    if ((k1 in rss) && (k2 in rss)) printf "marginal memory (200k - 100k, 1 thread): %.0f bytes/sphere\n", (rss[k2] - rss[k1]) * 1024 / 100000
  }' "$WORK/results.txt" | tee "$WORK/table.md"
