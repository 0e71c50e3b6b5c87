#!/usr/bin/env bash
# Command-line tests of feather-pattern: --help, --version, a bad flag, each
# preset, a parameter file, determinism, and bad input (a clear message
# naming the file and key, a non-zero exit, nothing under the final name).
# usage: feather_pattern.sh BIN_DIR
set -u
bin="$1/feather-pattern"
. "$(dirname "$0")/harness.sh"

"$bin" --help >"$tmp/help" 2>&1; rc=$?
check "--help exits 0 and documents --cells and --seed" "[ $rc = 0 ] && grep -q -- --cells '$tmp/help' && grep -q -- --seed '$tmp/help'"
"$bin" --version >"$tmp/version" 2>&1; rc=$?
check "--version names the tool" "[ $rc = 0 ] && grep -q 'feather-pattern [0-9]' '$tmp/version'"
"$bin" spots -o "$tmp/x.exr" --no-such-flag >"$tmp/err" 2>&1; rc=$?
check "an unknown flag is refused" "[ $rc != 0 ] && grep -q -- '--no-such-flag' '$tmp/err'"
"$bin" spots >"$tmp/err" 2>&1; rc=$?
check "a missing -o is refused" "[ $rc != 0 ]"

cat >"$tmp/small.json" <<'JSON'
{"version": 1, "colors": [[1, 0, 0], [0, 0, 1]], "mesh": {"sections": 16, "across": 4},
 "stages": [{"time": 3, "rho": 4, "mitosis_time": [1, 0], "initial": [20, 300]}]}
JSON
"$bin" "$tmp/small.json" -o "$tmp/a.exr" --cells "$tmp/a.fpat" --width 32 --height 64 --seed 3 2>"$tmp/err"; rc=$?
check "a parameter file runs and writes the image and the cells" "[ $rc = 0 ] && [ -s '$tmp/a.exr' ] && [ -s '$tmp/a.fpat' ]"
check "the image is OpenEXR" "head -c 4 '$tmp/a.exr' | od -An -tx1 | grep -q '76 2f 31 01'"
check "the pattern file starts with its magic" "head -c 8 '$tmp/a.fpat' | grep -q FPATTERN"
check "the summary counts the cells per type" "grep -q '[0-9]* cells (type 0: [0-9]*, type 1: 300)' '$tmp/err'"
"$bin" "$tmp/small.json" -o "$tmp/b.exr" --cells "$tmp/b.fpat" --width 32 --height 64 --seed 3 --threads 2 -q
check "the same seed gives the same cells whatever the threads" "cmp -s '$tmp/a.fpat' '$tmp/b.fpat'"
"$bin" "$tmp/small.json" -o "$tmp/c.exr" --cells "$tmp/c.fpat" --width 32 --height 64 --seed 4 -q
check "another seed gives other cells" "! cmp -s '$tmp/a.fpat' '$tmp/c.fpat'"
"$bin" "$tmp/small.json" -o "$tmp/r.exr" --view rest --width 32 --height 64 -q; rc=$?
check "--view rest writes an image" "[ $rc = 0 ] && [ -s '$tmp/r.exr' ]"

for preset in eyespot stripes spots; do
  "$bin" $preset -o "$tmp/$preset.exr" --width 16 --height 16 -q; rc=$?
  check "the preset $preset runs" "[ $rc = 0 ] && [ -s '$tmp/$preset.exr' ]"
done

"$bin" "$tmp/missing.json" -o "$tmp/m.exr" >"$tmp/err" 2>&1; rc=$?
check "a missing file fails and names it" "[ $rc != 0 ] && grep -q missing.json '$tmp/err' && [ ! -e '$tmp/m.exr' ]"
printf '{"version": 1, "colors": [[1, 0, 0]' >"$tmp/bad.json"
"$bin" "$tmp/bad.json" -o "$tmp/m.exr" >"$tmp/err" 2>&1; rc=$?
check "malformed JSON fails and names the file" "[ $rc != 0 ] && grep -q 'bad.json' '$tmp/err' && [ ! -e '$tmp/m.exr' ]"
sed 's/"rho": 4/"rho": 4, "w_rr": 1/' "$tmp/small.json" >"$tmp/key.json"
"$bin" "$tmp/key.json" -o "$tmp/m.exr" >"$tmp/err" 2>&1; rc=$?
check "an unknown key fails and names it" "[ $rc != 0 ] && grep -q 'key.json: stages\[0\].w_rr: unknown key' '$tmp/err'"
sed 's/"time": 3/"time": "long"/' "$tmp/small.json" >"$tmp/type.json"
"$bin" "$tmp/type.json" -o "$tmp/m.exr" >"$tmp/err" 2>&1; rc=$?
check "a wrong type fails and names the key" "[ $rc != 0 ] && grep -q 'stages\[0\].time: expected a number' '$tmp/err'"
sed 's/"mitosis_time": \[1, 0\]/"mitosis_time": [1]/' "$tmp/small.json" >"$tmp/count.json"
"$bin" "$tmp/count.json" -o "$tmp/m.exr" >"$tmp/err" 2>&1; rc=$?
check "a per-type array of the wrong length names the key" "[ $rc != 0 ] && grep -q 'mitosis_time: expected one number per colour' '$tmp/err'"
"$bin" "$tmp/small.json" -o "$tmp/no/such/dir/m.exr" >"$tmp/err" 2>&1; rc=$?
check "an unwritable output fails and names it" "[ $rc != 0 ] && grep -q 'no/such/dir/m.exr' '$tmp/err'"
check "no temporary file is left behind" "! ls '$tmp' | grep -q tmp"

finish
