# The programs: thin command-line fronts over the libraries below them.
# Nothing includes or links anything in this folder.
function(feathers_program name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE feathers_warnings ${ARGN})
  set_target_properties(${name} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
    INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endfunction()

# ribgen: frames of RIB from a skin cache and a groom.
feathers_program(ribgen ribgen_main.cpp feathers_frames CLI11::CLI11 Threads::Threads)
add_dependencies(ribgen feather_detail)
# feather-bake: a RIB file with every feather_detail procedural expanded.
feathers_program(feather-bake feather_bake_main.cpp feathers_frames CLI11::CLI11)
add_dependencies(feather-bake feather_detail)
# feather-pattern: pattern files and their images from a parameter file.
feathers_program(feather-pattern feather_pattern_main.cpp feathers_pattern_tools CLI11::CLI11)
# feather-preview: a RIB frame rendered through the DSO.
feathers_program(feather-preview feather_preview_main.cpp feathers_preview feathers_io CLI11::CLI11)
add_dependencies(feather-preview feather_detail)
# feather-runprogram: the helper a renderer runs for RunProgram.
feathers_program(feather-runprogram feather_runprogram_main.cpp feathers_runprogram)

install(TARGETS ribgen feather-bake feather-pattern feather-preview feather-runprogram
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
