file(GLOB UGRASP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ugrasp_cli ${UGRASP_CLI_SOURCES})
set_target_properties(ugrasp_cli PROPERTIES OUTPUT_NAME ugrasp)
target_link_libraries(ugrasp_cli PRIVATE ugrasp::ugrasp CLI11::CLI11 nlohmann_json::nlohmann_json
                                         yaml-cpp ugrasp_warnings)
if(UGRASP_INSTALL)
  install(TARGETS ugrasp_cli RUNTIME DESTINATION bin)
endif()
