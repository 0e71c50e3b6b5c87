# The Python package "feathers": feathers/__init__.py over the compiled
# feathers._core, laid out in the build tree as it is installed, so that
# PYTHONPATH=build/python imports it.
set(FEATHERS_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/feathers)

pybind11_add_module(feathers_python MODULE module.cpp)
target_link_libraries(feathers_python PRIVATE feathers_frames feathers_pattern feathers_warnings)
file(RELATIVE_PATH feathers_python_to_lib
     ${CMAKE_INSTALL_PREFIX}/${FEATHERS_PYTHON_INSTALL_DIR}/feathers
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(feathers_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${FEATHERS_PYTHON_DIR}
  INSTALL_RPATH "$ORIGIN/${feathers_python_to_lib}")
# bake() and Generator(bake=True) run the real DSO.
add_dependencies(feathers_python feather_detail)

set(feathers_python_files __init__.py _core.pyi py.typed)
foreach(f ${feathers_python_files})
  configure_file(feathers/${f} ${FEATHERS_PYTHON_DIR}/${f} COPYONLY)
  install(FILES feathers/${f} DESTINATION ${FEATHERS_PYTHON_INSTALL_DIR}/feathers)
endforeach()
install(TARGETS feathers_python LIBRARY DESTINATION ${FEATHERS_PYTHON_INSTALL_DIR}/feathers)
