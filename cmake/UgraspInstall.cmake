include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/ugrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/generated/ugrasp/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ugrasp)
install(TARGETS ugrasp ${UGRASP_COMPONENT_TARGETS} ugrasp_ompl EXPORT ugraspTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ugraspTargets NAMESPACE ugrasp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ugrasp)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ugraspConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/ugraspConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ugrasp)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ugraspConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ugraspConfig.cmake ${PROJECT_BINARY_DIR}/ugraspConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ugrasp)

# pkg-config, for users outside CMake (nanoflann's habit).
set(UGRASP_PC_LIBS "")
foreach(t IN LISTS UGRASP_COMPONENT_TARGETS)
  get_target_property(type ${t} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    string(PREPEND UGRASP_PC_LIBS "-l${t} ")
  endif()
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/cmake/ugrasp.pc.in ${PROJECT_BINARY_DIR}/ugrasp.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/ugrasp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ugrasp)
