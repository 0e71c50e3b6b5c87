# feathers_core: the feather model, Bezier maths, expansion, payload codec and
# RIB writer. No Ri, no file I/O.
add_library(feathers_core STATIC
  feather.cpp
  expand.cpp
  payload.cpp
  rib_writer.cpp
  shading.cpp
  vane.cpp)
add_library(feathers::core ALIAS feathers_core)
target_include_directories(feathers_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(feathers_core PUBLIC glm::glm PRIVATE feathers_warnings)
target_compile_features(feathers_core PUBLIC cxx_std_17)
set_target_properties(feathers_core PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  EXPORT_NAME core
  OUTPUT_NAME feathers_core)
