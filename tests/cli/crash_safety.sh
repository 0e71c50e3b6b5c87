#!/usr/bin/env bash
# Crash safety of ribgen: SIGKILL in the middle of a frame range (once while
# it simulates the frames' states, once while it writes frames) leaves no
# file under a final name that is truncated, and a rerun completes the range.
# "Whole" is checked three ways: every frame and archive parses completely
# with the project's RIB reader and ends with its last request (FrameEnd,
# AttributeEnd), and every file under a final name, state files included, is
# byte-identical to the same file of an uninterrupted run. Every run writes
# into the same folder (frames name it in their archive search path).
# usage: crash_safety.sh BIN_DIR SOURCE_DIR
set -u
bin="$1"
src="$2"
groom="$src/examples/bird.groom.json"
frames=1-8
. "$(dirname "$0")/harness.sh"
pid=
trap '[ -n "$pid" ] && kill -KILL "$pid" 2>/dev/null; rm -rf "$tmp"' EXIT
ribgen() {  # output folder
  "$bin/ribgen" "$groom" --frames "$frames" --out "$1" --threads 1 -q
}
final_names() {  # folder: every file but the temporaries, relative
  (cd "$1" && find . -type f ! -name '*.tmp.*' | sort)
}
# Starts ribgen on out, waits until `count` files match `pattern` under out,
# then kills it with SIGKILL. False if ribgen finished first.
kill_when() {  # out, pattern, count
  ribgen "$1" 2>/dev/null &
  pid=$!
  local waited=0
  while kill -0 "$pid" 2>/dev/null; do
    if [ "$(find "$1" -name "$2" ! -name '*.tmp.*' 2>/dev/null | wc -l)" -ge "$3" ]; then
      kill -KILL "$pid"
      wait "$pid" 2>/dev/null
      pid=
      return 0
    fi
    sleep 0.02
    waited=$((waited + 1))
    [ $waited -gt 15000 ] && break
  done
  wait "$pid" 2>/dev/null
  pid=
  return 1
}
# The checks on a folder left by a killed run.
check_whole() {  # label, out
  local label=$1 out=$2 bad=0 f
  for f in "$out"/bird.[0-9][0-9][0-9][0-9].rib; do
    [ -e "$f" ] || continue
    if [ "$(grep -v '^[[:space:]]*$' "$f" | tail -n 1 | tr -d '[:space:]')" != FrameEnd ] ||
       ! "$bin/feather-bake" --strict --detail 1 --archive-path "$out" "$f" -o - >/dev/null 2>&1; then
      echo "  not whole: $f"
      bad=$((bad + 1))
    fi
  done
  check "$label: every frame file ends with FrameEnd and bakes completely (archives inlined)" "[ $bad = 0 ]"
  bad=0
  for f in "$out"/bird.[0-9][0-9][0-9][0-9].*_*.rib; do
    [ -e "$f" ] || continue
    if [ "$(grep -v '^[[:space:]]*$' "$f" | tail -n 1 | tr -d '[:space:]')" != AttributeEnd ] ||
       ! "$bin/feather-bake" --strict --detail 1 "$f" -o - >/dev/null 2>&1; then
      echo "  not whole: $f"
      bad=$((bad + 1))
    fi
  done
  check "$label: every archive ends with AttributeEnd and bakes completely" "[ $bad = 0 ]"
  bad=0
  while read -r f; do
    cmp -s "$out/$f" "$tmp/ref/$f" || { echo "  differs from the uninterrupted run: $f"; bad=$((bad + 1)); }
  done < <(final_names "$out")
  check "$label: every file under a final name (states included) is that of an uninterrupted run" "[ $bad = 0 ]"
}

out="$tmp/out"
ribgen "$out" 2>"$tmp/err"; rc=$?
check "an uninterrupted run writes the range" "[ $rc = 0 ] && [ -s '$out/bird.0008.rib' ]"
mv "$out" "$tmp/ref"
final_names "$tmp/ref" >"$tmp/ref.list"

# Killed while writing frames (all states simulated, some frames written).
if kill_when "$out" 'bird.[0-9][0-9][0-9][0-9].rib' 3; then
  check "killed while writing frames: some frames are missing" "[ ! -e '$out/bird.0008.rib' ]"
  check_whole "killed while writing frames" "$out"
else
  check "ribgen was killed in the middle of writing frames" false
fi
ribgen "$out" 2>"$tmp/err"; rc=$?
check "the rerun after a kill while writing frames exits 0" "[ $rc = 0 ]"
check "the rerun completes the range, identical to an uninterrupted run" \
      "final_names '$out' | cmp -s - '$tmp/ref.list' && diff -r -x '*.tmp.*' '$out' '$tmp/ref' >/dev/null"

rm -rf "$out"

# Killed while simulating (some states saved, no frame written yet).
if kill_when "$out" 'bird.[0-9][0-9][0-9][0-9].state' 3; then
  check_whole "killed while simulating" "$out"
else
  check "ribgen was killed in the middle of simulating" false
fi
ribgen "$out" 2>"$tmp/err"; rc=$?
check "the rerun after a kill while simulating exits 0" "[ $rc = 0 ]"
check "the rerun completes the range, identical to an uninterrupted run" \
      "final_names '$out' | cmp -s - '$tmp/ref.list' && diff -r -x '*.tmp.*' '$out' '$tmp/ref' >/dev/null"

finish
