#!/usr/bin/env bash
# soilsweep against LAMMPS and LIGGGHTS on the same settled bed (issue 8, bench/README.md "Peers").
#
# Case (a): monodisperse spheres d = 0.02 m, 2500 kg/m3, Hertz-Mindlin G = 5e6 Pa (E = 1.25e7), nu = 0.25,
# e = 0.5, mu = 0.5, no rolling resistance, gravity -z, box 0.6 m periodic in y and 0.6 m per tile
# periodic in x, frictional floor at z = 0, dt = 3.5e-5 s, skin 0.002 m, neighbour check every step.
# 20,000 spheres (the settled tile) and 100,000 (the tile repeated 5x along x); 1 and 2
# threads (soilsweep, OpenMP) or processes (peers, MPI). Every run: WARM steps, then STEPS timed steps
# ("Loop time"); the codes are run one after another inside each repetition, and the best of REPS
# counts, so all see the same machine load. The decks are written to bench/peers/ by this script.
#
# Prints a table of sphere-steps/s, per core (wall clock) and per CPU-second of the timed loop, the
# ratios, the core count and the load; last line:
#   soilsweep/LAMMPS ratio: X      (case (a), 100,000 spheres, 2 threads; METRIC=cpu (default): per
#                                  CPU-second, which a loaded shared machine does not distort; METRIC=wall)
#
# Environment: BUILD (soilsweep build dir, default build-peers), WORK (scratch, default BUILD/peers-work),
# TABLE_ONLY=1 (no runs: the table of WORK/results.tsv), REPS (3), STEPS (2000; 100k runs use STEPS/2), WARM (200), SIZES ("20000 100000"), THREADS ("1 2"),
# BED=shared|make (make: soilsweep fills and settles its own 20k bed; default shared when
# data/shared/bench-peers/bed_20k.bench.data.gz exists), LAMMPS_MODELS ("hertz hm": gran/hertz/history and
# granular hertz/material+mindlin+tsuji), NO_INSTALL=1 (do not apt-get), CASE_A=0 (skip case (a): the table
# then uses the earlier WORK/results.tsv), CASE_B=0 (skip case (b)); case (b): CB_CLUMPS (2200), CB_BOX (0.45 m),
# CB_DT (1e-5 s), CB_SETTLE (0.4 s simulated), CB_STEPS (1000); NATIVE=1 (default): soilsweep is also built
# with -DSOILSWEEP_NATIVE=ON (-march=native) in BUILD-native and timed beside the generic build in case (a)
# (rows soilsweep-native; the Debian LAMMPS and LIGGGHTS are generic builds, like soilsweep's default), NATIVE=0 skips it.
# MIXED=1 (default): soilsweep's generic build is also timed with --precision mixed (numerics.precision
# MIXED: float contact histories and sphere records, validated on the bevameter within 0.2 % of double;
# rows soilsweep-mixed; every peer runs in double), MIXED=0 skips it. The last line is double's.
# PIN_CPU (0): every code's one-thread (one-process) runs are pinned to this CPU with taskset, so that
# they run on the same core: the cores of a shared VM need not be equally fast (this 2-core VM's two
# differed by 21 % in one-thread speed on 2026-12-17, measured by taskset), and an unpinned run lands on
# either. PIN_CPU=none leaves them unpinned. Two-thread runs are not pinned. Before the runs, a short
# soilsweep run on each CPU prints how fast each one is.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=$(realpath -m "${BUILD:-$ROOT/build-peers}")  # absolute: the peers run inside WORK
WORK=${WORK:-$BUILD/peers-work}
REPS=${REPS:-3}
STEPS=${STEPS:-2000}
WARM=${WARM:-200}
SIZES=${SIZES:-"20000 100000"}
THREADS=${THREADS:-"1 2"}
LAMMPS_MODELS=${LAMMPS_MODELS:-"hertz hm"}
SHARED_BED=$ROOT/data/shared/bench-peers/bed_20k.bench.data.gz
BED=${BED:-$([ -f "$SHARED_BED" ] && echo shared || echo make)}
DECKS=$ROOT/bench/peers
mkdir -p "$WORK" "$DECKS"

# --- 1. the peers ----------------------------------------------------------------------------------
if ! command -v lmp >/dev/null || ! command -v liggghts >/dev/null || ! command -v mpirun >/dev/null; then
  if [ "${NO_INSTALL:-0}" = 1 ]; then echo "compare-peers: lmp/liggghts/mpirun missing and NO_INSTALL=1" >&2; exit 1; fi
  SUDO=$([ "$(id -u)" = 0 ] && echo "" || echo sudo)
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq lammps liggghts openmpi-bin >/dev/null
fi
MPIRUN=(mpirun --bind-to none -np)
[ "$(id -u)" = 0 ] && MPIRUN=(mpirun --allow-run-as-root --bind-to none -np)
export OMPI_MCA_btl_vader_single_copy_mechanism=none  # containers without CMA

# --- 2. soilsweep ----------------------------------------------------------------------------------
if [ ! -f "$BUILD/CMakeCache.txt" ]; then cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null; fi
cmake --build "$BUILD" -j2 --target peer_bench >/dev/null
PB=$BUILD/bench/peer_bench
NATIVE=${NATIVE:-1}
MIXED=${MIXED:-1}
PBN=
if [ "$NATIVE" = 1 ]; then
  [ -f "$BUILD-native/CMakeCache.txt" ] || cmake -S "$ROOT" -B "$BUILD-native" -DCMAKE_BUILD_TYPE=Release -DSOILSWEEP_NATIVE=ON >/dev/null
  cmake --build "$BUILD-native" -j2 --target peer_bench >/dev/null
  PBN=$BUILD-native/bench/peer_bench
fi

# --- 3. the bed --------------------------------------------------------------------------------------
if [ "$BED" = make ]; then
  [ -f "$WORK/bed_20k.data" ] || "$PB" make --out "$WORK/bed_20k.data" --spheres 20000 --threads 2
else
  gzip -dc "$SHARED_BED" >"$WORK/bed_20k.data"
fi
declare -A DATA
for n in $SIZES; do
  tiles=$((n / 20000))
  [ $((tiles * 20000)) = "$n" ] || { echo "compare-peers: sizes must be multiples of 20000 (got $n)" >&2; exit 2; }
  f=$WORK/bed_${n}.data
  [ "$tiles" = 1 ] && f=$WORK/bed_20k.data
  [ -f "$f" ] || "$PB" tile --data "$WORK/bed_20k.data" --tiles "$tiles" --out "$f"
  DATA[$n]=$f
done

# --- 4. the decks (same problem as shared/bench-peers/in.bench.*) -----------------------------------------
cat >"$DECKS/in.peer.lmp" <<'EOF'
# Written by bench/compare-peers.sh. Dense-bed throughput, LAMMPS (Debian 20220106), SI units.
# lmp -in in.peer.lmp -var data FILE -var model hertz|hm -var nsteps N -var nwarm W
# hertz: pair gran/hertz/history, kn = 4/3 E* (E* = 6.667e6 Pa), kt Mindlin ratio, gamma_n for e ~ 0.5
# hm   : pair granular hertz/material E = 1.25e7, e = 0.5, nu = 0.25, tangential mindlin, mu = 0.5, tsuji damping
variable data   index bed_20k.data
variable model  index hertz
variable nsteps index 2000
variable nwarm  index 200
units           si
atom_style      sphere
atom_modify     map array
boundary        p p fm
newton          off
comm_modify     vel yes
read_data       ${data}
neighbor        0.002 bin
neigh_modify    delay 0 every 1 check yes
if "${model} == hertz" then &
  "pair_style gran/hertz/history 8.889e6 7.619e6 6.7e5 3.35e5 0.5 1" &
  "pair_coeff * *" &
  "fix wall all wall/gran hertz/history 8.889e6 7.619e6 6.7e5 3.35e5 0.5 1 zplane 0.0 NULL" &
else &
  "pair_style granular" &
  "pair_coeff * * hertz/material 1.25e7 0.5 0.25 tangential mindlin NULL 1.0 0.5 damping tsuji" &
  "fix wall all wall/gran granular hertz/material 1.25e7 0.5 0.25 tangential mindlin NULL 1.0 0.5 damping tsuji zplane 0.0 NULL"
timestep        3.5e-5
fix             grav all gravity 9.81 vector 0 0 -1
fix             integ all nve/sphere
compute         cn all contact/atom
compute         zavg all reduce ave c_cn
thermo_style    custom step atoms ke c_zavg cpu
thermo_modify   norm no lost error
thermo          ${nwarm}
run             ${nwarm}
thermo          ${nsteps}
run             ${nsteps}
EOF
cat >"$DECKS/in.peer.liggghts" <<'EOF'
# Written by bench/compare-peers.sh. Dense-bed throughput, LIGGGHTS-PUBLIC 3.8.0 (Debian), SI units.
# liggghts -in in.peer.liggghts -var data FILE -var nsteps N -var nwarm W
# model hertz tangential history: Hertz-Mindlin, E = 1.25e7, nu = 0.25, e = 0.5, mu = 0.5
variable data   index bed_20k.data
variable nsteps index 2000
variable nwarm  index 200
atom_style      granular
atom_modify     map array
boundary        p p fm
newton          off
communicate     single vel yes
units           si
read_data       ${data}
neighbor        0.002 bin
neigh_modify    delay 0
fix             m1 all property/global youngsModulus peratomtype 1.25e7
fix             m2 all property/global poissonsRatio peratomtype 0.25
fix             m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix             m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style      gran model hertz tangential history
pair_coeff      * *
timestep        3.5e-5
fix             zwall all wall/gran model hertz tangential history primitive type 1 zplane 0.0
fix             grav all gravity 9.81 vector 0.0 0.0 -1.0
fix             integr all nve/sphere
compute         cn all contact/atom
compute         zavg all reduce ave c_cn
thermo_style    custom step atoms ke c_zavg cpu
thermo_modify   norm no lost error
thermo          ${nwarm}
run             ${nwarm}
thermo          ${nsteps}
run             ${nsteps}
EOF

cat >"$DECKS/in.clumps.liggghts" <<'EOF'
# Written by bench/compare-peers.sh. Case (b): EEPA triple clumps, LIGGGHTS-PUBLIC 3.8.0 (Debian),
# model edinburgh + fix multisphere, SI units. The same problem as `peer_bench clumps`:
# liggghts -in in.clumps.liggghts -var nclumps N -var L BOX -var dt DT -var settle STEPS -var nwarm W -var nsteps N
# 3-sphere clumps r = 0.01 m, spacing 0.01 m, 2500 kg/m3, five size classes (scale 0.8..1.2, number
# fractions 0.05/0.25/0.4/0.25/0.05 given to LIGGGHTS as mass fractions), EEPA: E = 1.25e7 (G 5 MPa),
# nu 0.25, e 0.5, mu 0.6, UnloadingStiffness 2 (lambda_p 0.5), n = chi = 1.5, f0 -60 N, no surface
# energy (fixKc on with coefficientAdhesionStiffness 0: k_adh = 0, and the k_adh iteration that can
# hang on wall contacts is not entered), rolling friction cdt 0.01, floor z = 0 with the same model.
variable nclumps index 2200
variable L       index 0.45
variable dt      index 1e-5
variable settle  index 40000
variable nsteps  index 1000
variable nwarm   index 100
atom_style      granular
atom_modify     map array
boundary        p p fm
newton          off
communicate     single vel yes
units           si
region          reg block 0 ${L} 0 ${L} 0 0.7 units box
create_box      1 reg
neighbor        0.002 bin
neigh_modify    delay 0
fix             m1 all property/global youngsModulus peratomtype 1.25e7
fix             m2 all property/global poissonsRatio peratomtype 0.25
fix             m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix             m4 all property/global coefficientFriction peratomtypepair 1 0.6
fix             m5 all property/global coefficientRollingFriction peratomtypepair 1 0.01
fix             m6 all property/global UnloadingStiffness peratomtypepair 1 2.0
fix             m7 all property/global adhesionExponent scalar 1.5
fix             m8 all property/global overlapExponent scalar 1.5
fix             m9 all property/global pullOffForce peratomtypepair 1 -60.0
fix             m10 all property/global surfaceEnergy peratomtypepair 1 0.0
fix             m11 all property/global coefficientAdhesionStiffness peratomtypepair 1 0.0
pair_style      gran model edinburgh tangential history rolling_friction cdt fixKc on
pair_coeff      * *
timestep        ${dt}
fix             zwall all wall/gran model edinburgh tangential history rolling_friction cdt primitive type 1 zplane 0.0 fixKc on
fix             grav all gravity 9.81 vector 0.0 0.0 -1.0
fix             t1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 nspheres 3 ntry 1000000 spheres -0.008 0 0 0.008 0 0 0 0.008 0.008 0 0 0.008 type 1
fix             t2 all particletemplate/multisphere 15485867 atom_type 1 density constant 2500 nspheres 3 ntry 1000000 spheres -0.009 0 0 0.009 0 0 0 0.009 0.009 0 0 0.009 type 2
fix             t3 all particletemplate/multisphere 32452843 atom_type 1 density constant 2500 nspheres 3 ntry 1000000 spheres -0.010 0 0 0.010 0 0 0 0.010 0.010 0 0 0.010 type 3
fix             t4 all particletemplate/multisphere 32452867 atom_type 1 density constant 2500 nspheres 3 ntry 1000000 spheres -0.011 0 0 0.011 0 0 0 0.011 0.011 0 0 0.011 type 4
fix             t5 all particletemplate/multisphere 49979687 atom_type 1 density constant 2500 nspheres 3 ntry 1000000 spheres -0.012 0 0 0.012 0 0 0 0.012 0.012 0 0 0.012 type 5
fix             pdd all particledistribution/discrete 86028121 5 t1 0.0249 t2 0.1774 t3 0.3894 t4 0.3240 t5 0.0841
region          ins block 0 ${L} 0 ${L} 0.02 0.6 units box
fix             ins all insert/pack seed 100003 distributiontemplate pdd vel constant 0 0 0 insert_every once overlapcheck yes all_in yes orientation random region ins particles_in_region ${nclumps}
fix             ms all multisphere
compute         cn all contact/atom
compute         zavg all reduce ave c_cn
compute         kems all ke/multisphere
thermo_style    custom step atoms c_kems c_zavg cpu
thermo_modify   norm no lost ignore
thermo          5000
run             ${settle}
thermo          ${nwarm}
run             ${nwarm}
thermo          ${nsteps}
run             ${nsteps}
EOF

# --- 5. the runs ---------------------------------------------------------------------------------------
RES=$WORK/results.tsv
load() { cut -d' ' -f1 /proc/loadavg; }
# peer run: prints "loop_s cpu_pct" of the timed (second) run from the log
peer_times() {
  awk '/^Loop time of/ {t = $4} /% CPU use with/ {c = $1; sub("%", "", c)} END {if (t == "") exit 1; print t, (c == "" ? "nan" : c)}' "$1"
}
PIN_CPU=${PIN_CPU:-0}
pin() {  # pin THREADS: the command prefix of a run with that many threads (processes)
  if [ "$1" = 1 ] && [ "$PIN_CPU" != none ] && command -v taskset >/dev/null; then echo "taskset -c $PIN_CPU"; fi
}
cpu_speeds() {  # one-thread soilsweep rate on each CPU (20k bed, 400 steps): how unequal the cores are
  local c out
  for c in $(seq 0 $(($(nproc) - 1))); do
    out=$(taskset -c "$c" "$PB" run --data "$WORK/bed_20k.data" --threads 1 --warm 50 --steps 400)
    printf ' cpu%s %s' "$c" "$(awk '{for (i = 1; i < NF; ++i) if ($i == "rate") printf "%.3g", $(i+1)}' <<<"$out")"
  done
}
run_all() {
: >"$RES"
echo "compare-peers: $(date -u +%FT%TZ), $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), load $(load)"
if command -v taskset >/dev/null; then
  echo "  one-thread speed of each CPU (soilsweep, 20k bed, sphere-steps/s):$(cpu_speeds); one-thread runs pinned to: $PIN_CPU"
fi
for rep in $(seq 1 "$REPS"); do
  for n in $SIZES; do
    steps=$STEPS
    [ "$n" -gt 20000 ] && steps=$((STEPS / 2))
    for t in $THREADS; do
      # shellcheck disable=SC2046  # pin's prefix is meant to split into words
      out=$($(pin "$t") "$PB" run --data "${DATA[$n]}" --threads "$t" --warm "$WARM" --steps "$steps")
      read -r s cpu <<<"$(awk '{for (i = 1; i < NF; ++i) {if ($i == "time_s") s = $(i+1); if ($i == "cpu_s") c = $(i+1)} print s, c}' <<<"$out")"
      printf 'soilsweep\t%s\t%s\t%s\t%s\t%s\t%s\n' "$n" "$t" "$steps" "$s" "$cpu" "$(load)" >>"$RES"
      if [ -n "$PBN" ]; then
        out=$($(pin "$t") "$PBN" run --data "${DATA[$n]}" --threads "$t" --warm "$WARM" --steps "$steps")
        read -r s cpu <<<"$(awk '{for (i = 1; i < NF; ++i) {if ($i == "time_s") s = $(i+1); if ($i == "cpu_s") c = $(i+1)} print s, c}' <<<"$out")"
        printf 'soilsweep-native\t%s\t%s\t%s\t%s\t%s\t%s\n' "$n" "$t" "$steps" "$s" "$cpu" "$(load)" >>"$RES"
      fi
      if [ "$MIXED" = 1 ]; then
        out=$($(pin "$t") "$PB" run --data "${DATA[$n]}" --threads "$t" --warm "$WARM" --steps "$steps" --precision mixed)
        read -r s cpu <<<"$(awk '{for (i = 1; i < NF; ++i) {if ($i == "time_s") s = $(i+1); if ($i == "cpu_s") c = $(i+1)} print s, c}' <<<"$out")"
        printf 'soilsweep-mixed\t%s\t%s\t%s\t%s\t%s\t%s\n' "$n" "$t" "$steps" "$s" "$cpu" "$(load)" >>"$RES"
      fi
      for m in $LAMMPS_MODELS; do
        [ "$m" = hm ] && [ "$n" -gt 20000 ] && continue  # the slower LAMMPS style only on the 20k bed
        log=$WORK/lmp_${m}_${n}_${t}.log
        (cd "$WORK" && OMP_NUM_THREADS=1 $(pin "$t") "${MPIRUN[@]}" "$t" lmp -in "$DECKS/in.peer.lmp" -log "$log" -screen none \
          -var data "${DATA[$n]}" -var model "$m" -var nsteps "$steps" -var nwarm "$WARM")
        read -r s pct <<<"$(peer_times "$log")"
        printf 'LAMMPS-%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$m" "$n" "$t" "$steps" "$s" \
          "$(awk -v s="$s" -v p="$pct" -v t="$t" 'BEGIN {print (p == "nan" ? "nan" : s * p / 100 * t)}')" "$(load)" >>"$RES"
      done
      # LIGGGHTS prints no CPU use: CPU-seconds of the timed loop = CPU of the whole run minus CPU of the
      # same run with 0 timed steps (read_data + warm-up), both measured by /usr/bin/time over mpirun
      log=$WORK/liggghts_${n}_${t}.log
      for ns in 0 "$steps"; do
        (cd "$WORK" && OMP_NUM_THREADS=1 $(pin "$t") /usr/bin/time -f "%U %S" -o "$WORK/time_$ns.txt" "${MPIRUN[@]}" "$t" liggghts \
          -in "$DECKS/in.peer.liggghts" -log "$log" -screen none -var data "${DATA[$n]}" -var nsteps "$ns" -var nwarm "$WARM")
      done
      read -r s pct <<<"$(peer_times "$log")"
      cpu=$(awk 'FNR == 1 {c[++k] = $1 + $2} END {print c[2] - c[1]}' "$WORK/time_0.txt" "$WORK/time_$steps.txt")
      printf 'LIGGGHTS\t%s\t%s\t%s\t%s\t%s\t%s\n' "$n" "$t" "$steps" "$s" "$cpu" "$(load)" >>"$RES"
    done
  done
  echo "  repetition $rep of $REPS done (load $(load))"
done
}
# TABLE_ONLY=1: print the table of an earlier (possibly interrupted) run's WORK/results.tsv
[ "${TABLE_ONLY:-0}" = 1 ] || [ "${CASE_A:-1}" != 1 ] || run_all
# --- 5b. case (b): EEPA triple clumps against LIGGGHTS model edinburgh + fix multisphere ----------------
# Each code inserts and settles its own bed (a multisphere body cannot be read from a data file): the
# same clump template and size classes, count, box, material, time step and settle time, then the same
# timed steps. dt 1e-5 s: at the paper's 3.5e-5 s LIGGGHTS's edinburgh + multisphere bed with f0 = -60 N
# gains energy from the first floor impacts and loses atoms (bench/README.md); soilsweep runs both.
CASE_B=${CASE_B:-1}
CB_CLUMPS=${CB_CLUMPS:-2200}
CB_BOX=${CB_BOX:-0.45}
CB_DT=${CB_DT:-1e-5}
CB_SETTLE=${CB_SETTLE:-0.4}
CB_STEPS=${CB_STEPS:-1000}
CB_RES=$WORK/caseb.tsv
caseb_row() {  # caseb_row CODE THREADS STEPS REP < peer_bench output: one row of CB_RES
  awk -v code="$1" -v t="$2" -v ns="$3" -v rep="$4" -v l="$(load)" '{for (i = 1; i < NF; ++i) {if ($i == "spheres") n = $(i+1); if ($i == "time_s") s = $(i+1); if ($i == "contacts_per_sphere") c = $(i+1)}
    printf "%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n", code, n, t, ns, s, c, l, rep}' >>"$CB_RES"
}
run_caseb() {
  : >"$CB_RES"
  local settle_steps
  settle_steps=$(awk -v s="$CB_SETTLE" -v d="$CB_DT" 'BEGIN {printf "%d", s / d + 0.5}')
  echo "case (b): $CB_CLUMPS clumps, box $CB_BOX m, dt $CB_DT s, settle $CB_SETTLE s, $CB_STEPS timed steps (load $(load))"
  for t in $THREADS; do
    # REPS pairs, each a clump run (the fastest of REPS blocks of timed steps after one settle) and then
    # the Hertz 20k bed of case (a) at the same thread count: the clumps' cost per sphere against the
    # Hertz bed of the same minute, pair by pair (this VM's speed drifts by +-15 % between minutes, more
    # than the ratio's margin; case (a)'s best ran up to 15 minutes earlier). The rate against LIGGGHTS
    # is the best of the clump runs, as case (a)'s cells. LIGGGHTS's one run (its settle: ~1 min).
    for rep in $(seq 1 "$REPS"); do
      out=$($(pin "$t") "$PB" clumps --clumps "$CB_CLUMPS" --box "$CB_BOX" --dt "$CB_DT" --settle "$CB_SETTLE" --threads "$t" --warm "$WARM" --steps "$CB_STEPS" --reps "$REPS")
      echo "  $out"
      caseb_row soilsweep "$t" "$CB_STEPS" "$rep" <<<"$out"
      caseb_row soilsweep-hertz "$t" "$STEPS" "$rep" <<<"$($(pin "$t") "$PB" run --data "$WORK/bed_20k.data" --threads "$t" --warm "$WARM" --steps "$STEPS")"
      tail -1 "$CB_RES" | awk -F'\t' '{printf "  soilsweep Hertz 20k, %s thr, right after: %.4g sphere-steps/s\n", $3, $2 * $4 / $5}'
    done
    log=$WORK/liggghts_clumps_${t}.log
    (cd "$WORK" && OMP_NUM_THREADS=1 $(pin "$t") "${MPIRUN[@]}" "$t" liggghts -in "$DECKS/in.clumps.liggghts" -log "$log" -screen "$WORK/liggghts_clumps_${t}.screen" \
      -var nclumps "$CB_CLUMPS" -var L "$CB_BOX" -var dt "$CB_DT" -var settle "$settle_steps" -var nwarm "$WARM" -var nsteps "$CB_STEPS") >/dev/null
    # last "Loop time" = the timed run; atoms and c_zavg from its last thermo line
    awk -v t="$t" -v l="$(load)" -v ns="$CB_STEPS" '/^Loop time of/ {s = $4} NF == 5 && $1 ~ /^[0-9]+$/ {n = $2; z = $4}
      END {printf "LIGGGHTS\t%s\t%s\t%s\t%s\t%s\t%s\n", n, t, ns, s, z, l}' "$log" >>"$CB_RES"
    tail -1 "$CB_RES" | awk -F'\t' '{printf "  LIGGGHTS %s atoms, %s procs: %s s for %s steps\n", $2, $3, $5, $4}'
  done
}
[ "${TABLE_ONLY:-0}" = 1 ] || [ "$CASE_B" != 1 ] || run_caseb
# contacts per sphere as each code counts them (timed run, last thermo line: c_zavg)
for f in "$WORK"/lmp_hertz_20000_1.log "$WORK"/liggghts_20000_1.log; do
  [ -f "$f" ] && awk -v f="$(basename "$f")" '/^ *Step/ {h = 1; next} h && NF >= 5 && $1 ~ /^[0-9]+$/ {z = $4} END {printf "  %s: contacts/sphere %s\n", f, z}' "$f"
done
echo "  soilsweep: $("$PB" run --data "$WORK/bed_20k.data" --threads 1 --warm 0 --steps 1 | grep -o 'contacts_per_sphere [0-9.]*\|bytes_per_sphere [0-9]*\|bytes_per_pair [0-9]*' | tr '\n' ' ')(bytes: 1 thread)"

# --- 6. the table --------------------------------------------------------------------------------------
LIGGGHTS_STYLES=$(cd "$WORK" && liggghts -log none -h 2>/dev/null || true)
if ! grep -qw edinburgh <<<"$LIGGGHTS_STYLES" || ! grep -qw multisphere <<<"$LIGGGHTS_STYLES"; then
  CASEB="the Debian LIGGGHTS build lacks model edinburgh and/or fix multisphere: not run"
elif [ ! -s "$CB_RES" ]; then
  CASEB="not run (CASE_B=0 or TABLE_ONLY without an earlier $CB_RES)"
else
  # per core, wall clock; the clump cost against soilsweep's own Hertz spheres (20k bed): those timed right after
  # the clumps (the figure for the target), and case (a)'s best (earlier minutes)
  CASEB=$(awk -F'\t' 'FNR == NR { if ($1 == "soilsweep" && $2 == 20000) { r = $2 * $4 / $5; if (r > hm[$3]) hm[$3] = r } next }
    { r = $2 * $4 / $5; if (!(($1, $3) in rate) || r > rate[$1, $3]) rate[$1, $3] = r; n[$1, $3] = $2; c[$1, $3] = $6; T[$3] = 1
      if (NF >= 8) { pr[$1, $3, $8] = r; if ($8 > np[$3]) np[$3] = $8 } }
    END {
      printf "EEPA triple clumps, f0 = -60 N (LIGGGHTS model edinburgh + fix multisphere; soilsweep peer_bench clumps)\\n"
      for (t in T) for (k = 1; k <= 2; ++k) { code = (k == 1 ? "soilsweep" : "LIGGGHTS")
        if ((code, t) in rate) printf "  %-10s %6d spheres %2d thr: %11.4g sphere-steps/s, %11.4g per core, contacts/sphere %s\\n", code, n[code, t], t, rate[code, t], rate[code, t] / t, c[code, t] }
      for (t in T) if (("soilsweep", t) in rate && ("LIGGGHTS", t) in rate)
        printf "  soilsweep/LIGGGHTS (b), %d thr: %.2f\\n", t, rate["soilsweep", t] / rate["LIGGGHTS", t]
      for (t in T) {  # the pairs: Hertz rate / clump rate of each, their median (mawk: no asort)
        m = 0; list = ""
        for (k = 1; k <= np[t]; ++k) if (("soilsweep", t, k) in pr && ("soilsweep-hertz", t, k) in pr) {
          v = pr["soilsweep-hertz", t, k] / pr["soilsweep", t, k]; list = list sprintf(" %.2f", v)
          for (j = m; j > 0 && q[j] > v; --j) q[j + 1] = q[j]
          q[j + 1] = v; ++m }
        if (m > 0) printf "  soilsweep EEPA clumps per-sphere cost / Hertz spheres (20k, each run right after the clumps), %d thr: median %.2f of %d pairs (%s) (issue 22 target <= 1.25)\\n", t, (m % 2 ? q[(m + 1) / 2] : (q[m / 2] + q[m / 2 + 1]) / 2), m, substr(list, 2)
      }
      for (t in T) if (("soilsweep", t) in rate && (t in hm))
        printf "  soilsweep EEPA clumps per-sphere cost / Hertz spheres (a, 20k, best of case a), %d thr: %.2f\\n", t, hm[t] / rate["soilsweep", t]
    }' "$RES" "$CB_RES")
fi
awk -F'\t' -v metric="${METRIC:-cpu}" -v cores="$(nproc)" -v sizes="$SIZES" -v thr="$THREADS" -v caseb="$CASEB" '
  { key = $1 SUBSEP $2 SUBSEP $3; r = $2 * $4 / $5; if (!(key in best) || r > best[key]) {best[key] = r; cpu[key] = ($6 == "nan" || $6 == "" ? 0 : $2 * $4 / $6)}
    lo = (lo == "" || $7 + 0 < lo + 0 ? $7 : lo); hi = ($7 + 0 > hi + 0 ? $7 : hi) }
  END {
    nc = split("soilsweep soilsweep-native soilsweep-mixed LAMMPS-hertz LAMMPS-hm LIGGGHTS", C, " "); nn = split(sizes, N, " "); nt = split(thr, T, " ")
    printf "\nsphere-steps/s, best of the repetitions (machine: %d cores, load average %s..%s during the runs)\n", cores, lo, hi
    printf "%-14s %8s %4s %12s %12s %16s\n", "code", "spheres", "thr", "wall", "wall/core", "per CPU-second"
    for (a = 1; a <= nn; ++a) for (b = 1; b <= nt; ++b) for (c = 1; c <= nc; ++c) { k = C[c] SUBSEP N[a] SUBSEP T[b]; if (k in best)
      printf "%-14s %8d %4d %12.4g %12.4g %16s\n", C[c], N[a], T[b], best[k], best[k] / T[b], (cpu[k] > 0 ? sprintf("%.4g", cpu[k]) : "-") }
    printf "(soilsweep-native: -DSOILSWEEP_NATIVE=ON, -march=native; soilsweep, LAMMPS and LIGGGHTS: generic Debian/default builds;\n"
    printf " soilsweep-mixed: the generic build with numerics.precision MIXED, float histories and sphere records; the others double)\n"
    printf "\nratios soilsweep/peer per core (wall clock; in brackets: per CPU-second of the timed loop)\n"
    for (v = 1; v <= 3; ++v) for (a = 1; a <= nn; ++a) for (b = 1; b <= nt; ++b) for (c = 4; c <= nc; ++c) {
      k = C[c] SUBSEP N[a] SUBSEP T[b]; s = C[v] SUBSEP N[a] SUBSEP T[b]
      if ((k in best) && (s in best)) printf "  %s/%-13s %7d spheres, %d thr: %5.2f  [%s]\n", C[v], C[c], N[a], T[b], best[s] / best[k],
        (cpu[k] > 0 && cpu[s] > 0 ? sprintf("%.2f", cpu[s] / cpu[k]) : "-") }
    k = "LAMMPS-hertz" SUBSEP 100000 SUBSEP 2; s = "soilsweep" SUBSEP 100000 SUBSEP 2
    if (metric == "wall") last = ((k in best) && (s in best)) ? sprintf("%.2f", best[s] / best[k]) : "n/a (run SIZES with 100000 and THREADS with 2)"
    else last = (cpu[k] > 0 && cpu[s] > 0) ? sprintf("%.2f", cpu[s] / cpu[k]) : "n/a (run SIZES with 100000 and THREADS with 2)"
    printf "\nlast line: ratio per %s (METRIC=cpu|wall)\n", (metric == "wall" ? "core, wall clock" : "CPU-second of the timed loop")
    printf "\ncase (b): %s\n", caseb
    printf "soilsweep/LAMMPS ratio: %s\n", last
  }' "$RES"
