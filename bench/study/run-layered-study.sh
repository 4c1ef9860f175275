#!/usr/bin/env bash
# Layered DEM study (issue 7): "measured" curves from a two-layer `tiny` bed with a fine, soft top layer
# (bench/study/layered/fine-over-coarse.textproto; 12 seeds on each of the 0.06 and 0.08 m plates), a
# database of homogeneous `tiny` beds built by the real service: the DEM end-to-end test's 8 (grain
# radius 0.01 m) and, unless FINE=0, the same 8 with 0.005 m grains (a grain-size axis), then
# `soilsweep diagnose --db --extend local`. Prints the shape effects and the gain rows.
#   [FINE=0] bench/study/run-layered-study.sh [OUT] [BIN] [SEEDS]   (defaults: a temp dir, build/cli/soilsweep, 12)
# Cost on 2 cores (2026-12-14): ~25 s per run (3,000 spheres, dt 1.7e-5 s), 24 runs 5 min 45 s; the
# coarse database 7 s, the fine half ~4 min; the diagnosis with its extension runs 20 s (coarse) to a few min.
set -uo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:-$(mktemp -d "${TMPDIR:-/tmp}/soilsweep-layered.XXXXXX")}
bin=${2:-$here/build/cli/soilsweep}
seeds=${3:-12}
spec=$here/bench/study/layered/fine-over-coarse.textproto
mkdir -p "$out"
for d in 0.06 0.08; do
  for s in $(seq 11 $((10 + seeds))); do
    dir=$out/run-$d-$s
    [ -f "$dir/trace.csv" ] && continue
    while [ "$(jobs -rp | wc -l)" -ge 2 ]; do sleep 0.2; done
    "$bin" run "$spec" --quiet --out "$dir" --set numerics.seed=$s --set bevameter.diameter_m=$d >"$dir.log" 2>&1 &
  done
done
wait
for d in 0.06 0.08; do
  f=$out/measured-$d.csv
  printf '# soilsweep run of %s, seeds 11..%d\ntrial,plate_diameter_m,sinkage_m,pressure_Pa\n' "$(basename "$spec")" $((10 + seeds)) >"$f"
  for s in $(seq 11 $((10 + seeds))); do
    t=$out/run-$d-$s/trace.csv
    if [ -f "$t" ]; then tail -n +2 "$t" | awk -F, -v s=$s -v d=$d '{print "seed" s "," d "," $5 "," $4}' >>"$f"
    else echo "plate $d seed $s: no trace ($(tail -1 "$out/run-$d-$s.log"))"; fi
  done
done
cat >"$out/homogeneous.textproto" <<'SWEEP'
name: "homogeneous-tiny"
base_preset: "tiny"
base { bevameter { save_interval_s: 0.0025 } numerics { rayleigh_fraction: 0.06 } }
axes { path: "material.static_friction" values: ["0.2", "0.6"] }
axes { path: "material.eepa.pull_off_force_n" values: ["0", "-60"] }
axes { path: "bevameter.diameter_m" values: ["0.06", "0.08"] }
SWEEP
sed -e 's/name: "homogeneous-tiny"/name: "homogeneous-tiny-fine"/' \
  -e 's/numerics { rayleigh_fraction: 0.06 } }/numerics { rayleigh_fraction: 0.06 } particle { sphere_radius_m: 0.005 sphere_spacing_m: 0.005 } }/' \
  "$out/homogeneous.textproto" >"$out/homogeneous-fine.textproto"
if [ ! -f "$out/homogeneous.db" ]; then
  "$bin" sweep "$out/homogeneous.textproto" --workers 2 --db "$out/homogeneous.db" --spool "$out/spool" >/dev/null
  [ "${FINE:-1}" = 0 ] || "$bin" sweep "$out/homogeneous-fine.textproto" --workers 2 --db "$out/homogeneous.db" --spool "$out/spool" >/dev/null
fi
cp "$out/homogeneous.db" "$out/extended.db"
"$bin" diagnose "$out"/measured-*.csv --db "$out/extended.db" --extend local --json --threads 1 >"$out/diagnose.json" 2>"$out/diagnose.err"
"$bin" diagnose "$out"/measured-*.csv --db "$out/extended.db" --report "$out/diagnose.md" >/dev/null 2>&1
python3 - "$out/diagnose.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
keep = ('delta_bic', 'trials', 'offset_p_value', 'exponent_jump', 'exponent_jump_p_value', 'knee_depth_m_by_plate',
        'knee_depth_scaling_exponent', 'gradient_p_value')
for e in j['effects']:
    if e['id'] in ('seating_offset', 'layered_bed', 'depth_gradient'):
        print(e['id'], 'detected' if e['detected'] else 'not detected', {k: v for k, v in e['evidence'].items() if k in keep}, e['parameters'])
for r in j['gain'].get('rows', []):
    print('gain', r['effect'], '|', r['extension'], '| rmse ln p', r['rmse_ln_p_before'], '->', r['rmse_ln_p_after'],
          '| held-out', r.get('heldout_rmse_ln_p_before'), '->', r.get('heldout_rmse_ln_p_after'))
PY
echo "output: $out"
