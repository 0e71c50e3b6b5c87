# bench_subdivide: feather_detail's Subdivide, loaded as a renderer loads it,
# against the published procedural written directly (published_procedural.h)
# and a naive per-barb baseline, on a fixed workload and on the payloads of
# the example's frame 1 (written by ribgen's library at start). Run it pinned
# to one core, e.g.
#   taskset -c 1 bench/bench_subdivide --benchmark_repetitions=3
add_executable(bench_subdivide bench_subdivide.cpp published_procedural.cpp)
target_link_libraries(bench_subdivide PRIVATE feathers_frames feathers_ri feathers_core feathers_pattern
                      feathers_warnings benchmark::benchmark ${CMAKE_DL_LIBS})
target_compile_definitions(bench_subdivide PRIVATE
  FEATHERS_DSO_PATH="$<TARGET_FILE:feather_detail>" FEATHERS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_subdivide feather_detail)

# bench_bezier: De Casteljau against the Bernstein form.
add_executable(bench_bezier bench_bezier.cpp)
target_link_libraries(bench_bezier PRIVATE feathers_core feathers_warnings benchmark::benchmark)

# bench_ribgen: seconds and bytes per frame for the example creature and for
# 10,000 feathers on a 100,000-triangle mesh.
add_executable(bench_ribgen bench_ribgen.cpp)
target_link_libraries(bench_ribgen PRIVATE feathers_frames feathers_warnings benchmark::benchmark)
target_compile_definitions(bench_ribgen PRIVATE FEATHERS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# bench_skin: SkinQuery build and refit of a 100,000-triangle sphere, and
# closest-point queries per second.
add_executable(bench_skin bench_skin.cpp)
target_link_libraries(bench_skin PRIVATE feathers_frames feathers_warnings benchmark::benchmark)

# bench_interpenetration: seconds per resolve_interpenetration of 10,000
# feathers on a sphere.
add_executable(bench_interpenetration bench_interpenetration.cpp)
target_link_libraries(bench_interpenetration PRIVATE feathers_frames feathers_warnings benchmark::benchmark)

# bench_pattern: one pigmentation-pattern simulation ending with 5,000 cells,
# colour lookups per barb point (raster, kd-tree, and a brute-force baseline)
# and decoding a pattern file. Run it pinned to one core, e.g.
#   taskset -c 1 bench/bench_pattern
add_executable(bench_pattern bench_pattern.cpp)
target_link_libraries(bench_pattern PRIVATE feathers_pattern feathers_warnings benchmark::benchmark)

# bench_rib_writer: RibWriter's megabytes per second against snprintf("%g"),
# and in each encoding (ASCII, binary, gzip).
add_executable(bench_rib_writer bench_rib_writer.cpp)
target_link_libraries(bench_rib_writer PRIVATE feathers_frames feathers_warnings benchmark::benchmark)

# bench_lod: the example at three distances, with feather_detail's level of
# detail and at full detail, rendered by the preview: curves emitted,
# preview seconds and covered pixels (a report for bench/run.sh).
add_executable(bench_lod bench_lod.cpp)
target_link_libraries(bench_lod PRIVATE feathers_preview feathers_frames feathers_warnings)
target_compile_definitions(bench_lod PRIVATE
  FEATHERS_DSO_PATH="$<TARGET_FILE:feather_detail>" FEATHERS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_lod feather_detail)
