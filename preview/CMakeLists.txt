# feathers_preview: renders a RIB frame through the real feather_detail DSO
# (scene reading, ribbon rasterisation, the C++ shading model, EXR and PNG
# output). ZLIB comes with libopenexr-dev (zlib1g-dev). Not exported: its
# headers are not installed.
add_library(feathers_preview STATIC scene.cpp raster.cpp image_io.cpp)
add_library(feathers::preview ALIAS feathers_preview)
target_link_libraries(feathers_preview PUBLIC feathers_core feathers_ri
  PRIVATE feathers_io feathers_warnings ZLIB::ZLIB Threads::Threads
          ${CMAKE_DL_LIBS})
set_target_properties(feathers_preview PROPERTIES EXPORT_NAME preview)

