#!/usr/bin/env bash
# Captures the user-visible outputs of a soilsweep binary (every --json output of the read-side
# commands, the diagnosis against the shipped database, the reproduction document) into OUTDIR, so
# that a refactor can be shown to change nothing: run it with the binary before and after, then
#   diff -r BEFORE AFTER                      (the text), or
#   bench/json-equal.py BEFORE AFTER          (JSON compared by value: layout may change, values not)
# (dates in reproduction.md are the only expected difference). Also the text, CSV and Markdown
# outputs of the same commands, and export. Paths of this checkout are written as ROOT, so snapshots
# of two checkouts compare. status and submit need a running scheduler and are not captured.
# Usage: bench/behaviour-snapshot.sh BIN OUTDIR
set -u
bin=$(realpath "$1"); out=$2
root=$(cd "$(dirname "$0")/.." && pwd)
data=$root/data/shared/data
[ -d "$data" ] || data=$root/../shared/data
mkdir -p "$out"; out=$(realpath "$out")
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cp "$root/data/paper-coarse.db" "$tmp/pc.db"; cp "$root/data/fidelity.db" "$tmp/fid.db"
run() {  # name, command...: stdout, stderr (log lines without timestamps) and exit status
  local name=$1; shift
  (cd "$root" && "$@") >"$out/$name.out" 2>"$out/$name.err.raw"
  echo "rc=$?" >>"$out/$name.out"
  sed -E 's/^\[[0-9: .-]+\] //' "$out/$name.err.raw" >"$out/$name.err"; rm -f "$out/$name.err.raw"
}
run spec-show-json "$bin" spec show presets/paper.textproto --json
run spec-show-tiny "$bin" spec show tiny --set material.static_friction=0.4 --set bevameter.diameter_m=0.06
run spec-validate-sweep "$bin" spec validate sweeps/paper.textproto
run spec-bad "$bin" spec show tiny --set material.static_friction=-1
for soil in lhs1 pond-silt; do
  f=$data/bevameter-frankiezoo/$soil.csv
  [ -f "$f" ] || continue
  run fit-$soil-json "$bin" fit "$f" --json
  run fit-$soil-bekker-json "$bin" fit "$f" --law bekker --json
  run fit-$soil-compare-json "$bin" fit "$f" --law compare --json
  run match-$soil-l2-json "$bin" match --db "$tmp/pc.db" --measured "$f" --rule l2 --json
  run diagnose-$soil-json "$bin" diagnose "$f" --db "$tmp/pc.db" --json
  run diagnose-$soil-nodb-json "$bin" diagnose "$f" --json
  run fit-$soil-text "$bin" fit "$f"
  run fit-$soil-pool-json "$bin" fit "$f" --pool --json
  run fit-$soil-offset-json "$bin" fit "$f" --law offset --json
  run fit-$soil-two-segment-json "$bin" fit "$f" --law two-segment --json
  run fit-$soil-reece-json "$bin" fit "$f" --law reece --c-kpa 1 --gamma-kn-m3 15 --json
  run fit-$soil-reece-text "$bin" fit "$f" --law reece --c-kpa 1 --gamma-kn-m3 15
  run fit-$soil-bekker-text "$bin" fit "$f" --law bekker
  run fit-$soil-compare-text "$bin" fit "$f" --law compare
  run match-$soil-l2-text "$bin" match --db "$tmp/pc.db" --measured "$f" --rule l2
  run diagnose-$soil-text "$bin" diagnose "$f" --db "$tmp/pc.db" --report "$out/diagnose-$soil.md"
done
run fit-reece-missing "$bin" fit "$data/bevameter-frankiezoo/lhs1.csv" --law reece --json
run match-law-json "$bin" match --db "$tmp/pc.db" --k 1986 --n 0.69 --diameter 0.4 --rule eq6 --top 5 --json
run query-json "$bin" query --db "$tmp/pc.db" --json
run query-filter-json "$bin" query --db "$tmp/pc.db" --n-min 0.8 --k-max 5000 --json
run match-law-text "$bin" match --db "$tmp/pc.db" --k 1986 --n 0.69 --diameter 0.4 --rule eq6 --top 5
run query-text "$bin" query --db "$tmp/pc.db" --n-min 0.8
run query-csv "$bin" query --db "$tmp/pc.db" --csv
run export-json "$bin" export --db "$tmp/fid.db" --format json
run export-csv "$bin" export --db "$tmp/fid.db" --format csv
run export-curves-csv "$bin" export --db "$tmp/fid.db" --format csv --curves
run reproduce "$bin" reproduce --db "$tmp/pc.db" --sweep paper-coarse --out "$out/reproduction.md" \
  --figures "$out/reproduction" --job-threads 1 --fidelity-db "$tmp/fid.db"
sed -i -E 's#'"$tmp"'#TMP#g; s#'"$out"'#OUT#g; s#'"$root"'#ROOT#g' "$out"/*.out "$out"/*.err "$out"/*.md \
  "$out"/reproduction/*.gp 2>/dev/null
echo "snapshot in $out"
