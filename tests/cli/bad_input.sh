#!/usr/bin/env bash
# Command-line bad input of ribgen that the other scripts do not cover: an
# unknown flag, a corrupt map, a truncated state file, and inputs over the
# limits of docs/robustness.md. Each gets a message naming the file (and the
# limit's variable), exit status 1, and no frame under its final name.
# usage: bad_input.sh BIN_DIR SOURCE_DIR
set -u
bin="$1/ribgen"
src="$2"
. "$(dirname "$0")/harness.sh"
no_frames() {  # folder
  ! ls "$1" 2>/dev/null | grep -q '^tiny\.[0-9]*\.rib$'
}
cp "$src"/tests/data/tiny/* "$tmp/"
tiny="$tmp/tiny.groom.json"

"$bin" "$tiny" --out "$tmp/a" --frobnicate >"$tmp/err" 2>&1; rc=$?
check "an unknown flag fails and names it" "[ $rc != 0 ] && grep -q frobnicate '$tmp/err' && no_frames '$tmp/a'"

# A corrupt map: the groom's length read from a file that is not OpenEXR.
printf 'v/1\001 not an image' >"$tmp/corrupt.exr"
sed 's/"length": 0.3/"length": {"map": "corrupt.exr"}/' "$tiny" >"$tmp/map.json"
"$bin" "$tmp/map.json" --out "$tmp/b" >"$tmp/err" 2>&1; rc=$?
check "a corrupt map fails with status 1 and names the file" "[ $rc = 1 ] && grep -q 'corrupt.exr' '$tmp/err'"
check "a corrupt map leaves no frame" "no_frames '$tmp/b'"

# Over the limits.
FEATHERS_MAX_FACE_VERTICES=3 "$bin" "$tiny" --out "$tmp/c" >"$tmp/err" 2>&1; rc=$?
check "a face over FEATHERS_MAX_FACE_VERTICES fails, naming the file, line and variable" \
      "[ $rc = 1 ] && grep -q 'skin.0001.obj:[0-9]*: face has more than 3 vertices' '$tmp/err' && grep -q FEATHERS_MAX_FACE_VERTICES '$tmp/err' && no_frames '$tmp/c'"
FEATHERS_MAX_GROOM_BYTES=100 "$bin" "$tiny" --out "$tmp/d" >"$tmp/err" 2>&1; rc=$?
check "a groom over FEATHERS_MAX_GROOM_BYTES fails, naming the file and variable" \
      "[ $rc = 1 ] && grep -q 'tiny.groom.json: [0-9]* bytes, more than the limit of 100' '$tmp/err' && grep -q FEATHERS_MAX_GROOM_BYTES '$tmp/err' && no_frames '$tmp/d'"
FEATHERS_MAX_FACE_VERTICES=many "$bin" "$tiny" --out "$tmp/e" >"$tmp/err" 2>&1; rc=$?
check "a limit variable that is not a number fails and names it" \
      "[ $rc = 1 ] && grep -q 'FEATHERS_MAX_FACE_VERTICES=many: expected a positive integer' '$tmp/err'"
sed 's/"seed": 7,/"seed": 7, "max_follicles": 1,/' "$tiny" >"$tmp/many.json"
"$bin" "$tmp/many.json" --out "$tmp/f" >"$tmp/err" 2>&1; rc=$?
check "more follicles than max_follicles fails and names it" \
      "[ $rc = 1 ] && grep -q 'more than max_follicles 1' '$tmp/err' && no_frames '$tmp/f'"

# A truncated state file, then --reuse-dynamics.
"$bin" "$tiny" --out "$tmp/g" -q 2>/dev/null
state="$tmp/g/tiny.dynamics/tiny.0002.state"
if [ -s "$state" ]; then
  head -c 10 "$state" >"$state.cut" && mv "$state.cut" "$state"
  rm -f "$tmp/g/tiny.0002.rib"
  "$bin" "$tiny" --out "$tmp/g" --frames 2 --reuse-dynamics >"$tmp/err" 2>&1; rc=$?
  check "a truncated state file fails and names it" "[ $rc = 1 ] && grep -q 'tiny.0002.state' '$tmp/err' && [ ! -e '$tmp/g/tiny.0002.rib' ]"
else
  check "the tiny groom saves state files" false
fi

finish
