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
for f in bin/feather-bake lib/feathers/feather_detail.so include/feathers/feather_detail.h \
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
echo "install ok"
