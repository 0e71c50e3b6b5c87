# feathers_io: what comes in and goes out, and nothing that solves: the
# skin's caches (OBJ, PC2), the groom (JSON) with its maps (OpenEXR), the
# RIB reader (ASCII, binary, gzip) and the walker following its archives,
# Procedural2 requests, frame ranges, the renderers' names, safe output
# files (OpenEXR images among them) and the program's own folder.
add_library(feathers_io STATIC
  cache.cpp mesh.cpp groom.cpp texture_map.cpp rib_reader.cpp rib_walker.cpp
  procedural2_request.cpp output_file.cpp exr.cpp frame_range.cpp renderer_family.cpp paths.cpp)
add_library(feathers::io ALIAS feathers_io)
target_link_libraries(feathers_io PUBLIC feathers_core feathers_ri
  PRIVATE feathers_warnings OpenEXR::OpenEXR nlohmann_json::nlohmann_json ZLIB::ZLIB)
set_target_properties(feathers_io PROPERTIES EXPORT_NAME io)
