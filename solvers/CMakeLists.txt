# feathers_solvers: the geometry of a frame, with no I/O: skin queries,
# follicle placement, grooming, the barb solver, interpenetration and the
# rachis dynamics. It reads the groom's data (feathers_io's types) and
# never a file.
add_library(feathers_solvers STATIC
  skin_query.cpp placement.cpp grooming.cpp barb_solver.cpp interpenetration.cpp
  dynamics.cpp embree_support.cpp)
add_library(feathers::solvers ALIAS feathers_solvers)
target_link_libraries(feathers_solvers PUBLIC feathers_io
  PRIVATE feathers_warnings nanoflann::nanoflann embree Threads::Threads)
set_target_properties(feathers_solvers PROPERTIES EXPORT_NAME solvers)
