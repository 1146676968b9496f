file(GLOB UGRASP_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ugrasp_cli ${UGRASP_CLI_SOURCES})
# Two unity sources: both cores busy, CLI11 parsed twice rather than once per sub-command.
set_target_properties(ugrasp_cli PROPERTIES OUTPUT_NAME ugrasp UNITY_BUILD ${UGRASP_UNITY_BUILD}
                                           UNITY_BUILD_BATCH_SIZE 7)
target_link_libraries(ugrasp_cli PRIVATE ugrasp::ugrasp CLI11::CLI11 nlohmann_json::nlohmann_json
                                         yaml-cpp ugrasp_warnings)
if(UGRASP_INSTALL)
  install(TARGETS ugrasp_cli RUNTIME DESTINATION bin)
endif()
