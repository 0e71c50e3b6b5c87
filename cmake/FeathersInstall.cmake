# cmake --install puts feather_detail.so, the tools, the shaders and the
# public headers in the usual places, with a CMake package so that a studio's
# own plug-ins can find_package(feathers) and link feathers::core (the model,
# expansion, payload codec and RIB writer) and feathers::ri (the stub Ri layer).
include(CMakePackageConfigHelpers)

set(FEATHERS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/feathers)
set(FEATHERS_INSTALL_PROCEDURALDIR ${CMAKE_INSTALL_LIBDIR}/feathers)

install(TARGETS feather_detail
        LIBRARY DESTINATION ${FEATHERS_INSTALL_PROCEDURALDIR})
install(TARGETS feathers_core feathers_ri feathers_pattern feathers_pattern_tools feathers_io
                feathers_solvers feathers_frames feathers_warnings
        EXPORT feathersTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The headers of the exported libraries, and the DSO's C interface; not the
# preview's or the RunProgram helper's, whose libraries are not exported.
foreach(layer core ri pattern io solvers frames)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/feathers/${layer}
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/feathers)
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/include/feathers/dso/feather_detail.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/feathers/dso)
install(FILES ${PROJECT_SOURCE_DIR}/examples/scene.rib
        DESTINATION ${CMAKE_INSTALL_DATADIR}/feathers/examples)

install(EXPORT feathersTargets
        NAMESPACE feathers::
        DESTINATION ${FEATHERS_INSTALL_CMAKEDIR})
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/feathersConfig.cmake.in
  ${PROJECT_BINARY_DIR}/feathersConfig.cmake
  INSTALL_DESTINATION ${FEATHERS_INSTALL_CMAKEDIR}
  PATH_VARS FEATHERS_INSTALL_PROCEDURALDIR)
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/feathersConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/feathersConfig.cmake
              ${PROJECT_BINARY_DIR}/feathersConfigVersion.cmake
        DESTINATION ${FEATHERS_INSTALL_CMAKEDIR})
