#!/usr/bin/env bash
# The benchmark suite: builds feathers in Release with the benchmarks
# (build-bench beside the sources, or $FEATHERS_BENCH_BUILD), runs each on
# one core (taskset -c 1 when there is taskset) and prints one table, each
# figure beside its baseline from the same run and its target.
#
#   bash bench/run.sh            # the whole suite, a few minutes
#   FEATHERS_BENCH_QUICK=1 bash bench/run.sh   # one repetition, no 10k ribgen runs
#
# The 10,000-feather rows also run ribgen itself on the same sphere (written
# by bench_ribgen --write-sphere): frames per second with 1 and 2 threads
# (on cores 0 and 1) and the peak memory of a short and a long range.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=${FEATHERS_BENCH_BUILD:-$src/build-bench}
quick=${FEATHERS_BENCH_QUICK:-0}

cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release -DFEATHERS_BUILD_BENCHMARKS=ON \
      -DFEATHERS_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j2 >/dev/null

pin=()
if command -v taskset >/dev/null 2>&1 && taskset -c 1 true 2>/dev/null; then pin=(taskset -c 1); fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# run NAME [ARGS...]: the benchmark's CSV into $tmp/NAME.csv.
run() {
  local name=$1
  shift
  "${pin[@]}" "$build/bench/$name" --benchmark_format=csv "$@" >"$tmp/$name.csv" 2>/dev/null
}
# value NAME BENCHMARK COLUMN: one column of one benchmark's row.
value() {
  awk -F, -v bm="\"$2\"" -v key="$3" '
    NR == 1 { for (i = 1; i <= NF; ++i) { k = $i; gsub(/"/, "", k); col[k] = i }; next }
    $1 == bm && (key in col) { print $(col[key]); exit }' "$tmp/$1.csv"
}
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.1fx", a / b; else print "-" }'; }
fmt() { awk -v v="$1" -v s="${2:-1}" -v d="${3:-2}" 'BEGIN { if (v == "") print "-"; else printf "%.*f", d, v * s }'; }

# bench_subdivide prints its own summary of barbs per second (medians of
# three repetitions, the machine being shared), each beside its baseline.
reps=3
[ "$quick" = 1 ] && reps=1
"${pin[@]}" "$build/bench/bench_subdivide" --benchmark_repetitions=$reps \
  --benchmark_filter='BM_Subdivide/static_ribbons$|BM_NaiveBaseline|BM_PublishedBaseline|BM_Example/|BM_PublishedExample/' \
  >"$tmp/bench_subdivide.txt" 2>/dev/null
# The example at three distances through the preview, with and without
# level of detail.
"${pin[@]}" "$build/bench/bench_lod" >"$tmp/bench_lod.csv" 2>/dev/null
run bench_rib_writer
if [ "$quick" = 1 ]; then
  run bench_ribgen --benchmark_filter='BM_RibgenExample'
else
  run bench_ribgen
fi
run bench_pattern --benchmark_filter='BM_Simulate5000/24'

rate() { awk -v bm="$1" '$1 == bm && $3 == "M" { print $2 * 1e6; exit }' "$tmp/bench_subdivide.txt"; }
dso=$(rate BM_Subdivide/static_ribbons)
naive=$(rate BM_NaiveBaseline)
published=$(rate BM_PublishedBaseline)
rib=$(value bench_rib_writer BM_RibWriterFloats bytes_per_second)
printf_=$(value bench_rib_writer BM_PrintfFloats bytes_per_second)

# RIB bytes per frame: the example's frame 1 with procedurals, and baked flat.
"$build/bin/ribgen" "$src/examples/bird.groom.json" --frames 1 --out "$tmp/bird" \
  --procedural-searchpath "$build/dso:@" --quiet >/dev/null 2>&1 || true
proc_bytes=$(cat "$tmp"/bird/bird.0001*.rib 2>/dev/null | wc -c)
"$build/bin/feather-bake" "$tmp/bird/bird.0001.rib" -o "$tmp/flat.rib" \
  --procedural-path "$build/dso" --archive-path "$tmp/bird" -q >/dev/null 2>&1 || true
flat_bytes=$(wc -c <"$tmp/flat.rib" 2>/dev/null || echo 0)

row() { printf '| %s | %s | %s | %s |\n' "$1" "$2" "$3" "$4"; }
echo
echo "| measure | figure | baseline (same run) | target |"
echo "|---|---|---|---|"
# The example's own payloads, converted, subdivided at full detail and
# freed as a renderer does, against the published procedural on the same
# payloads; then the parts (decode: ConvertParameters and Free; Subdivide
# alone), as shares of the whole.
share() { awk -v whole="$1" -v part="$2" 'BEGIN { if (part > 0) printf "%.0f%%", 100 * whole / part; else print "-" }'; }
for kind in plain patterned; do
  label=("static ribbons" "13 CVs, varying pattern colours")
  target=("at least 1.5x, and 40 M" "at least 1.2x")
  k=0
  [ "$kind" = patterned ] && k=1
  ours=$(rate "BM_Example/$kind")
  base=$(rate "BM_PublishedExample/$kind")
  row "feather_detail on the example's frame 1 payloads, barbs/s (${label[$k]})" "$(fmt "$ours" 1e-6 1) M" \
      "published procedural $(fmt "$base" 1e-6 1) M ($(ratio "$ours" "$base"))" "${target[$k]}"
  row "  of its time: decode; Subdivide (expansion and emission)" \
      "$(share "$ours" "$(rate "BM_Example/${kind}_decode")"); $(share "$ours" "$(rate "BM_Example/${kind}_subdivide")")" "-" "-"
done
row "feather_detail Subdivide, barbs/s (64 feathers of 400 barbs, static ribbons)" "$(fmt "$dso" 1e-6 1) M" \
    "published procedural $(fmt "$published" 1e-6 1) M ($(ratio "$dso" "$published")); naive per-barb $(fmt "$naive" 1e-6 1) M ($(ratio "$dso" "$naive"))" \
    "faster than the naive baseline"
# What the renderer pays at three distances: the LOD's curves, preview
# seconds and covered pixels beside full detail's.
lod() { awk -F, -v d="$1" -v m="$2" -v c="$3" '$1 == d && $3 == m { print $c; exit }' "$tmp/bench_lod.csv"; }
pct() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.1f%%", 100 * a / b; else print "-" }'; }
for d in 0.65 2.6 6.5; do
  size=$(lod "$d" lod 2)
  lc=$(lod "$d" lod 5) fc=$(lod "$d" full 5)
  ls_=$(lod "$d" lod 6) fs_=$(lod "$d" full 6)
  lp=$(lod "$d" lod 7) fp=$(lod "$d" full 7)
  row "example at ${d} of the groom's camera distance (${size}): curves; preview s; covered pixels" \
      "$lc; $ls_; $lp" "full detail $fc ($(pct "$lc" "$fc")); $fs_; $fp ($(pct "$lp" "$fp"))" \
      "covered pixels within 2%, fewer curves"
done
row "RIB writer, MB/s" "$(fmt "$rib" 1e-6 0)" "printf(\"%g\") $(fmt "$printf_" 1e-6 0) ($(ratio "$rib" "$printf_"))" \
    "faster than printf, and exact"
ex_off=$(value bench_ribgen "BM_RibgenExample/0/real_time" s/frame)
for arg in 0 1 2; do
  # The example's own groom turns every solver on.
  label=("solvers off" "its groom's solvers (every one on)" "every solver on")
  ex=$(value bench_ribgen "BM_RibgenExample/$arg/real_time" s/frame)
  n=$(value bench_ribgen "BM_RibgenExample/$arg/real_time" feathers)
  base="-" target="-"
  if [ "$arg" = 2 ]; then
    base="solvers off $(fmt "$ex_off" 1 3) ($(ratio "$ex" "$ex_off"))" target="at most 0.1 s"
  fi
  row "ribgen, example ($(fmt "$n" 1 0) feathers), s/frame, ${label[$arg]}" "$(fmt "$ex" 1 3)" "$base" "$target"
done
ex_all=$(value bench_ribgen "BM_RibgenExample/2/real_time" s/frame)
ex_measure=$(value bench_ribgen "BM_RibgenExampleMeasure/real_time" s/frame)
row "ribgen, example, s/frame, every solver on and --measure" "$(fmt "$ex_measure" 1 3)" \
    "without --measure $(fmt "$ex_all" 1 3) ($(ratio "$ex_measure" "$ex_all"))" "at most 2x"
if [ "$quick" != 1 ]; then
  big_off=$(value bench_ribgen "BM_Ribgen10kFeathersOn100kTriangles/0/real_time" s/frame)
  for arg in 0 1 2; do
    label=("solvers off" "default solvers" "every solver on")
    big=$(value bench_ribgen "BM_Ribgen10kFeathersOn100kTriangles/$arg/real_time" s/frame)
    base="-" target="-"
    if [ "$arg" = 2 ]; then
      base="solvers off $(fmt "$big_off" 1 3) ($(ratio "$big" "$big_off"))" target="at most 0.5 s"
    fi
    row "ribgen, 10,000 feathers on 100,000 triangles, s/frame, ${label[$arg]}" "$(fmt "$big" 1 3)" "$base" "$target"
  done
  big_all=$(value bench_ribgen "BM_Ribgen10kFeathersOn100kTriangles/2/real_time" s/frame)
  big_measure=$(value bench_ribgen "BM_Ribgen10kMeasure/real_time" s/frame)
  row "ribgen, 10,000 feathers, s/frame, every solver on and --measure" "$(fmt "$big_measure" 1 3)" \
      "without --measure $(fmt "$big_all" 1 3) ($(ratio "$big_measure" "$big_all"))" "at most 2x"

  # ribgen itself over a range of the same sphere (9 frames, every solver
  # on): frames per second written with 1 and 2 threads from saved states,
  # and the peak resident memory of a whole run (simulation and frames) over
  # a short and a long range, one thread.
  sph="$tmp/sphere"
  "$build/bench/bench_ribgen" --write-sphere "$sph" 9
  # ribgen_sphere CPUS ARGS...: ribgen on the sphere, on the cores CPUS names
  # ("1", "0,1"; anything else: wherever it runs).
  ribgen_sphere() {
    local cpus=$1
    shift
    local on=()
    if [ ${#pin[@]} -gt 0 ] && taskset -c "$cpus" true 2>/dev/null; then on=(taskset -c "$cpus"); fi
    (cd "$sph" && "${on[@]}" "$build/bin/ribgen" sphere.groom.json -q "$@") >/dev/null 2>&1
  }
  seconds() {
    local t0 t1
    t0=$(date +%s.%N)
    "$@"
    t1=$(date +%s.%N)
    awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'
  }
  ribgen_sphere 1 --frames 1-9 --out "$sph/out" --simulate-only --threads 1
  s1=$(seconds ribgen_sphere 1 --frames 2-9 --out "$sph/out" --reuse-dynamics --threads 1)
  s2=$(seconds ribgen_sphere 0,1 --frames 2-9 --out "$sph/out" --reuse-dynamics --threads 2)
  fps1=$(awk -v s="$s1" 'BEGIN { print 8 / s }')
  fps2=$(awk -v s="$s2" 'BEGIN { print 8 / s }')
  row "ribgen, 10,000 feathers, every solver on, frames/s over 8 frames, 2 threads" "$(fmt "$fps2" 1 2)" \
      "1 thread $(fmt "$fps1" 1 2) ($(ratio "$fps2" "$fps1"))" "up to 2x (2 cores)"
  peak() {
    if [ -x /usr/bin/time ]; then
      (cd "$sph" && /usr/bin/time -f %M "${pin[@]}" "$build/bin/ribgen" sphere.groom.json -q \
         --threads 1 --frames "$1" --out "$sph/mem_$1" 2>&1 >/dev/null | tail -n 1)
    fi
  }
  short=$(peak 1-2)
  long=$(peak 1-9)
  row "ribgen, 10,000 feathers, every solver on, peak memory, MB, frames 1-9" "$(fmt "$long" 1e-3 0)" \
      "frames 1-2 $(fmt "$short" 1e-3 0) ($(ratio "$long" "$short"))" "no growth with the range"
fi
row "RIB bytes, example frame 1 with procedurals" "$proc_bytes" "baked flat $flat_bytes ($(ratio "$flat_bytes" "$proc_bytes") larger)" "-"
# The example's frame 12 (solvers off) in each RIB encoding: bytes of every
# file, the frame's files written per second, and the writer alone on 1M
# floats (in MB of the ASCII text's worth per second, so that the four compare).
labels=("ASCII" "binary" "gzip ASCII" "gzip binary")
targets=("-" "smaller than ASCII" "at most 40% of ASCII" "at most 40% of ASCII")
ascii_bytes=$(value bench_ribgen "BM_RibgenExampleEncoding/0/0/real_time" bytes/frame)
ascii_mbs=$(value bench_rib_writer "BM_RibEncodingFloats/0/0" bytes_per_second)
for k in 0 1 2 3; do
  f=$((k % 2)) c=$((k / 2))
  b=$(value bench_ribgen "BM_RibgenExampleEncoding/$f/$c/real_time" bytes/frame)
  w=$(value bench_ribgen "BM_RibgenExampleEncoding/$f/$c/real_time" bytes_per_second)
  e=$(value bench_rib_writer "BM_RibEncodingFloats/$f/$c" bytes_per_second)
  row "RIB ${labels[$k]}, example frame (solvers off): bytes; files written, MB/s; writer, MB/s of ASCII's worth" \
      "$(fmt "$b" 1 0); $(fmt "$w" 1e-6 1); $(fmt "$e" 1e-6 0)" \
      "ASCII $(fmt "$ascii_bytes" 1 0) bytes ($(awk -v a="$b" -v b="$ascii_bytes" 'BEGIN { printf "%.0f%%", 100 * a / b }')), writer $(fmt "$ascii_mbs" 1e-6 0)" \
      "${targets[$k]}"
done
sim=$(value bench_pattern BM_Simulate5000/24/iterations:2 s/simulation)
row "pattern simulation, 5,000 cells, s" "$(fmt "$sim" 1 2)" "-" "under 2 s"
