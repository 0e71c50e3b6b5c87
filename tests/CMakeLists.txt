# Every tests/test_*.cpp is one GoogleTest executable; each of its test cases
# is its own CTest entry. Tests that load the DSO find it, the golden files
# and the source tree through the compile definitions below.
include(GoogleTest)

set(FEATHERS_GOLDEN_DIR ${CMAKE_CURRENT_SOURCE_DIR}/golden)

file(GLOB FEATHERS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FEATHERS_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE feathers_frames feathers_ri feathers_core
                        feathers_warnings GTest::gtest GTest::gtest_main Threads::Threads
                        ${CMAKE_DL_LIBS})
  target_compile_definitions(${name} PRIVATE
    FEATHERS_DSO_PATH="$<TARGET_FILE:feather_detail>"
    FEATHERS_GOLDEN_DIR="${FEATHERS_GOLDEN_DIR}"
    FEATHERS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FEATHERS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(${name} feather_detail)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "FEATHERS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
target_link_libraries(test_placement PRIVATE feathers_frames)
target_link_libraries(test_texture_map PRIVATE feathers_frames OpenEXR::OpenEXR)
target_link_libraries(test_exr PRIVATE OpenEXR::OpenEXR)
target_link_libraries(test_groom PRIVATE feathers_frames nlohmann_json::nlohmann_json)

# Includes and links go one way down the layers (docs/architecture.md).
add_test(NAME layers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.sh ${PROJECT_SOURCE_DIR})

# The public C headers must be valid C.
add_executable(test_c_headers test_c_headers.c)
target_include_directories(test_c_headers PRIVATE ${PROJECT_SOURCE_DIR}/include)
set_target_properties(test_c_headers PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(test_c_headers PRIVATE feathers_warnings)
add_test(NAME c_headers COMMAND test_c_headers)

# feather_detail exports exactly the five procedural entry points (both
# ABIs) and defines no Ri* symbol.
add_test(NAME dso_exports
         COMMAND ${CMAKE_COMMAND} -DDSO=$<TARGET_FILE:feather_detail> -DNM=${CMAKE_NM}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)

# Command-line behaviour of feather-bake.
add_test(NAME cli_feather_bake
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/feather_bake.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})

# The committed example scene is what feather-example-scene writes.
add_test(NAME example_scene_up_to_date
         COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:feather-example-scene>
                 -DSCENE=${PROJECT_SOURCE_DIR}/examples/scene.rib
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/scene.rib
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_example_scene.cmake)

# cmake --install, then find_package(feathers) from a separate project.
add_test(NAME install_and_find_package
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})

# Command-line behaviour of ribgen.
add_test(NAME cli_ribgen
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/ribgen.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})

# The preview (feathers_preview, feather-preview) and the shaders.
target_link_libraries(test_preview PRIVATE feathers_preview feathers_frames OpenEXR::OpenEXR ZLIB::ZLIB)
# ribgen's shading binding and shadow passes, rendered through the preview.
target_link_libraries(test_ribgen_shading PRIVATE feathers_preview nlohmann_json::nlohmann_json)
add_test(NAME cli_feather_preview
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/feather_preview.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})
# Binary and gzip RIB from ribgen, through feather-bake and feather-preview.
add_test(NAME cli_binary_rib
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/binary_rib.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})

# The pigmentation-pattern library, its tools and feather-pattern.
target_link_libraries(test_pattern_shape PRIVATE feathers_pattern)
target_link_libraries(test_pattern_mclone PRIVATE feathers_pattern)
target_link_libraries(test_pattern_file PRIVATE feathers_pattern)
target_link_libraries(test_pattern_tools PRIVATE feathers_pattern_tools)
# The DSO's pattern colours, against patterns built in code.
target_link_libraries(test_dso PRIVATE feathers_pattern)
target_link_libraries(test_dso_golden PRIVATE feathers_pattern)
target_link_libraries(test_ribgen PRIVATE feathers_pattern)

# Command-line behaviour of feather-pattern.
add_test(NAME cli_feather_pattern
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/feather_pattern.sh ${PROJECT_BINARY_DIR}/bin)

# ribgen killed with SIGKILL in the middle of a frame range leaves nothing
# truncated under a final name, and a rerun completes the range.
add_test(NAME cli_crash_safety
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/crash_safety.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_crash_safety PROPERTIES TIMEOUT 600)

# ribgen's bad input beyond cli_ribgen: corrupt map, truncated state, limits.
add_test(NAME cli_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})

# The Python package, by pytest, against the goldens and the tools.
if(FEATHERS_PYTHON)
  add_test(NAME python_feathers
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_feathers PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FEATHERS_SOURCE_DIR=${PROJECT_SOURCE_DIR};FEATHERS_BINARY_DIR=${PROJECT_BINARY_DIR};FEATHERS_VERSION=${PROJECT_VERSION};PYTHONDONTWRITEBYTECODE=1")
endif()

# Farm jobs (docs/farm.md): the OpenCue spec valid against OpenCue's DTD
# (xmllint) with the layers and depends the stages need (XPath); the Tractor
# alfscript read by tclsh with the operators defined, its structure and
# dependencies checked; the Slurm job run on a real single-node cluster that
# the test starts and stops (slurm-wlm and munge, as root).
add_test(NAME farm_opencue_spec
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/opencue_check.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})
add_test(NAME farm_tractor_alfscript
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/tractor_check.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})
add_test(NAME farm_slurm_cluster
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/slurm_test.sh ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(farm_slurm_cluster PROPERTIES TIMEOUT 300)

# feather-runprogram through pipes, against the DSO; its protocol in process.
target_link_libraries(test_runprogram PRIVATE feathers_runprogram)
add_dependencies(test_runprogram feather-runprogram)
