# Fails when examples/scene.rib differs from what feather-example-scene writes.
execute_process(COMMAND ${TOOL} -o ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "feather-example-scene failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${SCENE} ${OUT} RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "${SCENE} is out of date: regenerate it with\n"
                      "  build/bin/feather-example-scene -o examples/scene.rib")
endif()
