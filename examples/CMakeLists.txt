# The programs that write the examples (not installed).
# feather-example-scene writes examples/scene.rib (a test checks that the
# committed scene is what it writes).
add_executable(feather-example-scene make_scene.cpp)
target_link_libraries(feather-example-scene PRIVATE feathers_io feathers_warnings)
set_target_properties(feather-example-scene PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# feather-example-bird writes the example creature: examples/bird/ (rest OBJ
# and PC2 cache), examples/maps/, examples/patterns/ and the grooms.
add_executable(feather-example-bird make_bird.cpp)
target_link_libraries(feather-example-bird PRIVATE feathers_solvers feathers_pattern_tools
                      nlohmann_json::nlohmann_json feathers_warnings)
set_target_properties(feather-example-bird PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
