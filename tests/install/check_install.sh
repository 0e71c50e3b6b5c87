#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds a consumer project
# against it with find_package(feathers), and runs it.
# usage: check_install.sh BUILD_DIR SOURCE_DIR
set -eu
build="$1"
src="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
for f in bin/feather-bake bin/feather-runprogram lib/feathers/feather_detail.so include/feathers/dso/feather_detail.h \
         lib/cmake/feathers/feathersConfig.cmake share/feathers/examples/scene.rib; do
  [ -e "$tmp/prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
cmake -S "$src/tests/install/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
      -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/consumer" -j2 >/dev/null
"$tmp/consumer/consumer"
# The installed tool finds the installed DSO by itself.
"$tmp/prefix/bin/feather-bake" "$tmp/prefix/share/feathers/examples/scene.rib" \
  -o "$tmp/baked.rib" --strict
# The installed RunProgram helper runs from the prefix.
"$tmp/prefix/bin/feather-runprogram" --version >/dev/null
# The installed Python package, when it was built, imports from the prefix
# and bakes through the installed DSO.
if [ -f "$build/python/feathers/__init__.py" ]; then
  pkg=$(find "$tmp/prefix" -path '*/feathers/__init__.py' -printf '%h\n' | head -1)
  [ -n "$pkg" ] || { echo "not installed: the Python package"; exit 1; }
  (cd "$tmp" && PYTHONPATH="$(dirname "$pkg")" /usr/bin/python3 - "$tmp" <<'PY'
import os, sys, feathers
tmp = sys.argv[1]
assert feathers.__file__.startswith(tmp), feathers.__file__
rib = os.path.join(tmp, "prefix", "share", "feathers", "examples", "scene.rib")
stats = feathers.bake(rib, os.path.join(tmp, "py_baked.rib"))
assert stats["procedurals_expanded"] > 0 and stats["procedurals_failed"] == 0, stats
assert open(os.path.join(tmp, "py_baked.rib"), "rb").read() == open(os.path.join(tmp, "baked.rib"), "rb").read()
PY
  ) || { echo "the installed Python package does not work"; exit 1; }
fi
echo "install ok"
