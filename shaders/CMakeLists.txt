# RenderMan shaders for feathers, installed as sources for the renderer's own
# shader compiler (shader, aqsl, ...).
file(GLOB FEATHERS_SHADER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.sl)
install(FILES ${FEATHERS_SHADER_SOURCES}
        DESTINATION ${CMAKE_INSTALL_DATADIR}/feathers/shaders)
