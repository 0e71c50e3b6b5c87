#!/usr/bin/env bash
# Every include of a feathers header goes one way: down the layers, never up
# nor sideways into a program's folder (docs/architecture.md). Checks each
# layer's sources and public headers against the layers it may include, and
# that each CMake target links only those.
# usage: check_layers.sh SOURCE_DIR
set -u
src=$1
status=0

# allowed LAYER: the layers whose headers LAYER may include (itself too).
allowed() {
  case $1 in
    core) echo "core" ;;
    ri) echo "core ri" ;;
    pattern) echo "core pattern" ;;
    pattern_tools) echo "core pattern io pattern_tools" ;;
    dso) echo "core ri pattern dso" ;;
    runprogram) echo "core ri pattern dso runprogram" ;;
    io) echo "core ri io" ;;
    solvers) echo "core io solvers" ;;
    frames) echo "core ri pattern io pattern_tools solvers frames" ;;
    preview) echo "core ri io preview" ;;
    programs | python | examples) echo "core ri pattern dso runprogram io pattern_tools solvers frames preview" ;;
  esac
}

# check LAYER FILE...: each file's feathers includes against LAYER's.
check() {
  local layer=$1 ok f inc used
  shift
  ok=" $(allowed "$layer") "
  for f in "$@"; do
    [ -f "$f" ] || continue
    while IFS= read -r inc; do
      used=${inc#feathers/}
      used=${used%%/*}
      # pattern/tools.h is the pattern tools' header, a layer above io.
      [ "$inc" = "feathers/pattern/tools.h" ] && used=pattern_tools
      if [[ $ok != *" $used "* ]]; then
        echo "${f#"$src"/}: $layer includes $inc (layer $used)"
        status=1
      fi
    done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]\(feathers\/[^">]*\)[">].*/\1/p' "$f")
  done
}

for layer in core ri dso runprogram io solvers frames preview programs python examples; do
  check "$layer" "$src/$layer"/*.cpp "$src/$layer"/*.h "$src/include/feathers/$layer"/*.h
done
check pattern "$src"/pattern/{shape,mclone,pattern}.cpp "$src"/include/feathers/pattern/{shape,mclone,pattern}.h
check pattern_tools "$src/pattern/tools.cpp" "$src/include/feathers/pattern/tools.h"

# layer_of TARGET: the layer a feathers library belongs to.
layer_of() {
  case $1 in
    feathers_procedural | feather_detail) echo dso ;;
    feathers_pattern_tools) echo pattern_tools ;;
    feathers_*) echo "${1#feathers_}" ;;
  esac
}

# Each library's links: target_link_libraries(TARGET ...) in every
# CMakeLists.txt of the layers, its feathers_* arguments against its layer's.
for cml in "$src"/{core,ri,pattern,dso,runprogram,io,solvers,frames,preview}/CMakeLists.txt; do
  while read -r target deps; do
    layer=$(layer_of "$target")
    [ -n "$layer" ] || continue
    ok=" $(allowed "$layer") "
    for d in $deps; do
      [ "$d" = feathers_warnings ] && continue
      used=$(layer_of "$d")
      if [[ $ok != *" $used "* ]]; then
        echo "${cml#"$src"/}: $target ($layer) links $d (layer $used)"
        status=1
      fi
    done
  done < <(tr '\n' ' ' <"$cml" | grep -o 'target_link_libraries([^)]*)' |
           sed 's/target_link_libraries(//; s/)//' |
           awk '{ printf "%s", $1; for (i = 2; i <= NF; ++i) if ($i ~ /^feathers?_/) printf " %s", $i; print "" }')
done

# Every header in include/feathers/ belongs to a layer's folder.
for h in "$src"/include/feathers/*.h; do
  [ -e "$h" ] && { echo "${h#"$src"/}: a header outside every layer's folder"; status=1; }
done
# Nothing outside programs/ names a program's source.
if grep -rn --include=CMakeLists.txt '_main\.cpp' "$src" --exclude-dir=programs --exclude-dir=build \
     --exclude-dir='build-*' --exclude-dir=tests | grep -v "^$src/programs/"; then
  echo "a program's source is built outside programs/"
  status=1
fi
[ $status = 0 ] && echo "layers ok"
exit $status
