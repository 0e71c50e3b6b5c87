# feathers_pattern: pigmentation patterns (the Clonal Mosaic model on the
# feather's rest shape, the pattern file and its per-process cache). Needs
# only feathers_core and GLM, so feather_detail can link it.
add_library(feathers_pattern STATIC shape.cpp mclone.cpp pattern.cpp)
add_library(feathers::pattern ALIAS feathers_pattern)
target_link_libraries(feathers_pattern PUBLIC feathers_core glm::glm
                      PRIVATE feathers_warnings Threads::Threads)
set_target_properties(feathers_pattern PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  EXPORT_NAME pattern
  OUTPUT_NAME feathers_pattern)

# feathers_pattern_tools: parameter files (JSON), presets and the
# feather-space image (OpenEXR), written through feathers_io's EXR writer;
# for the frames (ribgen) and feather-pattern. It sits above feathers_io,
# where feathers_pattern sits below the DSO.
add_library(feathers_pattern_tools STATIC tools.cpp)
add_library(feathers::pattern_tools ALIAS feathers_pattern_tools)
target_link_libraries(feathers_pattern_tools PUBLIC feathers_pattern
                      PRIVATE feathers_io feathers_warnings nlohmann_json::nlohmann_json)
set_target_properties(feathers_pattern_tools PROPERTIES EXPORT_NAME pattern_tools)

