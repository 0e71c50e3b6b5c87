# The command-line tests' harness, sourced by each script: a temporary
# folder $tmp removed on exit, check DESCRIPTION CONDITION (prints ok: or
# FAIL: and counts failures) and finish (the summary and the exit status).
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
check() {  # description, condition
  if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fails=$((fails + 1)); fi
}
finish() {
  [ $fails = 0 ] && echo "all passed" || echo "$fails failed"
  exit $((fails > 0))
}
