#!/usr/bin/env bash
# Command-line tests of feather-preview: --help, --version, the example
# scene, and bad input (each with a clear message, a non-zero exit and no
# output file).
# usage: feather_preview.sh BIN_DIR SOURCE_DIR
set -u
bin="$1/feather-preview"
src="$2"
. "$(dirname "$0")/harness.sh"

"$bin" --help >"$tmp/help" 2>&1; rc=$?
check "--help exits 0" "[ $rc = 0 ]"
check "--help documents --png, --resolution, --samples and --skin-check" \
  "grep -q -- --png '$tmp/help' && grep -q -- --resolution '$tmp/help' && grep -q -- --samples '$tmp/help' && grep -q -- --skin-check '$tmp/help'"

"$bin" --version >"$tmp/version" 2>&1; rc=$?
check "--version exits 0 and names the tool" "[ $rc = 0 ] && grep -q 'feather-preview [0-9]' '$tmp/version'"

"$bin" "$src/examples/scene.rib" -o "$tmp/scene.exr" --png "$tmp/scene.png" --resolution 96x72 \
  --samples 4 2>"$tmp/err"; rc=$?
check "the example scene renders" "[ $rc = 0 ] && [ -s '$tmp/scene.exr' ] && [ -s '$tmp/scene.png' ]"
check "the EXR starts with OpenEXR's magic number" "[ \"\$(head -c 4 '$tmp/scene.exr' | od -An -tx1 | tr -d ' ')\" = 762f3101 ]"
check "the PNG starts with PNG's signature" "[ \"\$(head -c 4 '$tmp/scene.png' | od -An -tx1 | tr -d ' ')\" = 89504e47 ]"
check "the summary counts 15 procedurals" "grep -q '15 procedurals subdivided' '$tmp/err'"
check "no temporary file is left behind" "[ -z \"\$(ls '$tmp' | grep tmp)\" ]"

"$bin" "$src/examples/scene.rib" -o "$tmp/again.exr" --resolution 96x72 --samples 4 --threads 2 -q 2>/dev/null
check "the image is the same for any thread count" "cmp -s '$tmp/scene.exr' '$tmp/again.exr'"

"$bin" "$src/examples/scene.rib" -o "$tmp/skin.exr" --resolution 96x72 --samples 4 --skin-check \
  >"$tmp/out" 2>"$tmp/err"; rc=$?
check "--skin-check exits 0 and writes the image" "[ $rc = 0 ] && [ -s '$tmp/skin.exr' ]"
check "--skin-check prints its line on stdout, the summary staying on stderr" \
  "grep -q 'procedurals subdivided' '$tmp/err' && [ \$(wc -l <'$tmp/out') = 1 ] && grep -Eq '^skin check: bare skin shows in [0-9]+\\.[0-9]% of the creature.s pixels \\([0-9]+ of [1-9][0-9]*; a pixel shows skin when more than half of its covered samples hit skin\\); on average [0-9]+\\.[0-9]% of a creature pixel.s covered samples hit skin$' '$tmp/out'"
"$bin" "$src/examples/scene.rib" -o "$tmp/skin2.exr" --resolution 96x72 --samples 4 --skin-check -q \
  >"$tmp/out2" 2>"$tmp/err"; rc=$?
check "--skin-check prints its line with -q too, and no summary" \
  "[ $rc = 0 ] && cmp -s '$tmp/out' '$tmp/out2' && [ ! -s '$tmp/err' ]"
check "--skin-check draws the skin blue: another image" "! cmp -s '$tmp/scene.exr' '$tmp/skin.exr'"

"$bin" "$tmp/missing.rib" -o "$tmp/out1.exr" >"$tmp/err" 2>&1; rc=$?
check "a missing input fails and names it" "[ $rc != 0 ] && grep -q 'missing.rib: cannot read' '$tmp/err' && [ ! -e '$tmp/out1.exr' ]"

"$bin" --frobnicate "$src/examples/scene.rib" -o "$tmp/out2.exr" >"$tmp/err" 2>&1; rc=$?
check "an unknown flag fails and names it" "[ $rc != 0 ] && grep -q frobnicate '$tmp/err' && [ ! -e '$tmp/out2.exr' ]"

"$bin" "$src/examples/scene.rib" -o "$tmp/out3.exr" --resolution 12by3 >"$tmp/err" 2>&1; rc=$?
check "a bad --resolution fails and names it" "[ $rc != 0 ] && grep -q '12by3' '$tmp/err' && [ ! -e '$tmp/out3.exr' ]"

printf 'WorldBegin\nSphere 1 -1 1 360 "unterminated\n' >"$tmp/bad.rib"
"$bin" "$tmp/bad.rib" -o "$tmp/out4.exr" >"$tmp/err" 2>&1; rc=$?
check "malformed RIB fails with file and line" "[ $rc != 0 ] && grep -q 'bad.rib:2: unterminated string' '$tmp/err' && [ ! -e '$tmp/out4.exr' ]"

printf 'Format 32 24 1\nWorldBegin\nFrobnicate 1\nFrobnicate 2\nSphere 1 -1 1 360\nWorldEnd\n' >"$tmp/unknown.rib"
"$bin" "$tmp/unknown.rib" -o "$tmp/out5.exr" >"$tmp/err" 2>&1; rc=$?
check "an unknown request is a warning, reported once" \
  "[ $rc = 0 ] && [ \$(grep -c 'warning: .*unknown.rib:3: Frobnicate' '$tmp/err') = 1 ] && [ \$(grep -c Frobnicate '$tmp/err') = 1 ] && [ -s '$tmp/out5.exr' ]"

"$bin" "$src/examples/scene.rib" -o "$tmp/no/such/dir/out.exr" --resolution 16x12 >"$tmp/err" 2>&1; rc=$?
check "an unwritable output fails and names it" "[ $rc != 0 ] && grep -q 'no/such/dir/out.exr' '$tmp/err'"

"$bin" "$src/examples/scene.rib" -o "$tmp/out6.exr" --png "$tmp/no/such/dir/out.png" --resolution 16x12 >"$tmp/err" 2>&1; rc=$?
check "an unwritable PNG fails and names it" "[ $rc != 0 ] && grep -q 'no/such/dir/out.png' '$tmp/err'"

finish
