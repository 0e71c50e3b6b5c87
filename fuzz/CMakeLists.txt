# libFuzzer targets, one per parser of outside input. Configure with
# -DFEATHERS_BUILD_FUZZERS=ON and clang++; fuzz/run.sh builds them with the
# project compiled under -fsanitize=fuzzer-no-link,address,undefined so that
# every library (and feather_detail.so) feeds coverage to the fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FEATHERS_BUILD_FUZZERS needs clang++ as the C++ compiler (libFuzzer); "
                      "this build uses ${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}). "
                      "Configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang, "
                      "or run fuzz/run.sh.")
endif()

# A fuzzer that names its input files (readers that take paths) writes them
# under a per-process temporary folder; see fuzz_support.h.
function(feathers_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE feathers_warnings ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

feathers_add_fuzzer(fuzz_payload feathers_core)
feathers_add_fuzzer(fuzz_pattern feathers_pattern)
feathers_add_fuzzer(fuzz_rib feathers_io)
feathers_add_fuzzer(fuzz_rib_binary feathers_io)
feathers_add_fuzzer(fuzz_rib_gzip feathers_io)
feathers_add_fuzzer(fuzz_obj feathers_io)
feathers_add_fuzzer(fuzz_pc2 feathers_io)
feathers_add_fuzzer(fuzz_groom feathers_io)
feathers_add_fuzzer(fuzz_exr feathers_io)

# The whole ConvertParameters + Subdivide path, through the built DSO loaded
# with dlopen under the stub Ri layer, as a renderer loads it: the fuzzer
# exercises exactly what ships (its version script, its static copy of the
# core), not a re-linked copy of its source.
feathers_add_fuzzer(fuzz_dso feathers_ri ${CMAKE_DL_LIBS})
target_compile_definitions(fuzz_dso PRIVATE FEATHERS_DSO_PATH="$<TARGET_FILE:feather_detail>")
add_dependencies(fuzz_dso feather_detail)

# feather-runprogram's request lines, through the serving loop and the
# expansion in process (the stub Ri layer's RIB writer).
feathers_add_fuzzer(fuzz_runprogram feathers_runprogram)
