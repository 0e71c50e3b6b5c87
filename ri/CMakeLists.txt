# libfeathers_ri: the stub Ri layer. Defines the Ri* calls of ri.h and hands
# them to a per-thread Target (RIB text, structured capture, or counts); also
# loads procedural DSOs the way a renderer does.
add_library(feathers_ri SHARED ri_stub.cpp ri_c.cpp procedural_host.cpp)
add_library(feathers::ri ALIAS feathers_ri)
target_link_libraries(feathers_ri PUBLIC feathers_core PRIVATE feathers_warnings ${CMAKE_DL_LIBS})
set_target_properties(feathers_ri PROPERTIES
  EXPORT_NAME ri
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
