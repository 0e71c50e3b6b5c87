# feathers_runprogram: the RunProgram protocol (request lines in, RIB and
# '\377' out) over the shared expansion, written through the stub Ri layer's
# RIB writer (the program a renderer runs is programs/feather-runprogram).
add_library(feathers_runprogram STATIC runprogram.cpp)
target_link_libraries(feathers_runprogram PUBLIC feathers_procedural feathers_ri
                      PRIVATE feathers_warnings)

