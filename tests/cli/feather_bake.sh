#!/usr/bin/env bash
# Command-line tests of feather-bake: --help, --version, the example, and
# bad input (each with a clear message, a non-zero exit and no output file).
# usage: feather_bake.sh BIN_DIR SOURCE_DIR
set -u
bin="$1/feather-bake"
src="$2"
. "$(dirname "$0")/harness.sh"

"$bin" --help >"$tmp/help" 2>&1; rc=$?
check "--help exits 0" "[ $rc = 0 ]"
check "--help documents --detail" "grep -q -- --detail '$tmp/help'"

"$bin" --version >"$tmp/version" 2>&1; rc=$?
check "--version exits 0 and names the tool" "[ $rc = 0 ] && grep -q 'feather-bake [0-9]' '$tmp/version'"

"$bin" "$src/examples/scene.rib" -o "$tmp/scene.rib" --strict 2>"$tmp/err"; rc=$?
check "the example bakes cleanly under --strict" "[ $rc = 0 ]"
check "the summary counts 15 procedurals" "grep -q '15 procedurals expanded' '$tmp/err'"
check "no procedural is left in the baked RIB" "! grep -q '^ *Procedural ' '$tmp/scene.rib'"
check "the baked RIB has curves" "grep -q '^ *Curves \"cubic\"' '$tmp/scene.rib'"
check "the baked RIB keeps the scene" "grep -q '^WorldEnd' '$tmp/scene.rib' && grep -q 'Sphere 1 -1 1 360' '$tmp/scene.rib'"

"$bin" "$src/examples/scene.rib" -o "$tmp/again.rib" -q 2>/dev/null
check "baking is deterministic" "cmp -s '$tmp/scene.rib' '$tmp/again.rib'"

"$bin" "$src/examples/scene.rib" -o "$tmp/low.rib" --detail 400 -q 2>/dev/null
check "a low detail gives a smaller file" "[ \$(stat -c %s '$tmp/low.rib') -lt \$(stat -c %s '$tmp/scene.rib') ]"

"$bin" "$tmp/missing.rib" -o "$tmp/out1.rib" >"$tmp/err" 2>&1; rc=$?
check "a missing input fails" "[ $rc != 0 ] && grep -q missing.rib '$tmp/err' && [ ! -e '$tmp/out1.rib' ]"

"$bin" --frobnicate "$src/examples/scene.rib" -o "$tmp/out2.rib" >"$tmp/err" 2>&1; rc=$?
check "an unknown flag fails and names it" "[ $rc != 0 ] && grep -q frobnicate '$tmp/err' && [ ! -e '$tmp/out2.rib' ]"

printf 'WorldBegin\nSphere 1 -1 1 360 "unterminated\n' >"$tmp/bad.rib"
"$bin" "$tmp/bad.rib" -o "$tmp/out3.rib" >"$tmp/err" 2>&1; rc=$?
check "malformed RIB fails with file and line" "[ $rc != 0 ] && grep -q 'bad.rib:2: unterminated string' '$tmp/err' && [ ! -e '$tmp/out3.rib' ]"

printf 'WorldBegin\nProcedural "DynamicLoad" ["feather_detail" "FD1 1 1 0 1 1 F nonsense"] [0 1 0 1 0 1]\nWorldEnd\n' >"$tmp/badpayload.rib"
"$bin" "$tmp/badpayload.rib" -o "$tmp/out4.rib" >"$tmp/err" 2>&1; rc=$?
check "a bad payload is reported by the DSO and skipped" "[ $rc = 0 ] && grep -q '^feather_detail: error: bad payload' '$tmp/err' && ! grep -q Curves '$tmp/out4.rib'"
"$bin" "$tmp/badpayload.rib" -o "$tmp/out5.rib" --strict >/dev/null 2>&1; rc=$?
check "--strict fails on a refused payload" "[ $rc = 2 ]"

"$bin" "$src/examples/scene.rib" -o "$tmp/no/such/dir/out.rib" >"$tmp/err" 2>&1; rc=$?
check "an unwritable output fails and names it" "[ $rc != 0 ] && grep -q 'no/such/dir/out.rib' '$tmp/err'"

printf 'ReadArchive "self.rib"\n' >"$tmp/self.rib"
"$bin" "$tmp/self.rib" -o "$tmp/out6.rib" >"$tmp/err" 2>&1; rc=$?
check "an archive including itself fails" "[ $rc != 0 ] && grep -q 'include itself' '$tmp/err' && [ ! -e '$tmp/out6.rib' ]"

finish
