# feathers_frames: a frame from the cache to files. The generator's stages
# (sample the skin, groom, solve, measure, group, encode, write), the frame
# loop over threads, the shading passes, baking and the farm jobs.
add_library(feathers_frames STATIC
  generator.cpp frame_rib.cpp frames.cpp dynamics_cache.cpp shading_passes.cpp bake.cpp farm.cpp)
add_library(feathers::frames ALIAS feathers_frames)
target_link_libraries(feathers_frames PUBLIC feathers_solvers feathers_io feathers_ri
  PRIVATE feathers_pattern_tools feathers_warnings Threads::Threads)
set_target_properties(feathers_frames PROPERTIES EXPORT_NAME frames)
