include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/ugrasp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/generated/ugrasp/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ugrasp)

# One export file per component (ugrasp-NAME-targets.cmake), so that find_package(ugrasp
# COMPONENTS ...) defines only the targets asked for and the packages they need (the component
# table of cmake/UgraspComponents.cmake), and one for the umbrella ugrasp::ugrasp.
set(cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/ugrasp)
get_property(UGRASP_COMPONENTS GLOBAL PROPERTY UGRASP_COMPONENTS)
get_property(packages_in_order GLOBAL PROPERTY UGRASP_PACKAGES)
set(UGRASP_CONFIG_TABLE "set(_ugrasp_components ${UGRASP_COMPONENTS})\n")
set(used_packages "")
foreach(c IN LISTS UGRASP_COMPONENTS)
  get_property(extra GLOBAL PROPERTY UGRASP_COMPONENT_EXTRA_${c})
  install(TARGETS ugrasp_${c} ${extra} EXPORT ugrasp-${c}-targets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT ugrasp-${c}-targets NAMESPACE ugrasp:: FILE ugrasp-${c}-targets.cmake
          DESTINATION ${cmake_dir})
  get_property(deps GLOBAL PROPERTY UGRASP_COMPONENT_DEPS_${c})
  get_property(pkgs GLOBAL PROPERTY UGRASP_COMPONENT_PACKAGES_${c})
  string(APPEND UGRASP_CONFIG_TABLE "set(_ugrasp_deps_${c} ${deps})\nset(_ugrasp_packages_${c} ${pkgs})\n")
  list(APPEND used_packages ${pkgs})
endforeach()
set(config_packages "")
foreach(p IN LISTS packages_in_order)
  if(p IN_LIST used_packages)
    get_property(find_args GLOBAL PROPERTY UGRASP_PACKAGE_FIND_${p})
    string(APPEND UGRASP_CONFIG_TABLE "set(_ugrasp_find_${p} ${find_args})\n")
    list(APPEND config_packages ${p})
  endif()
endforeach()
string(APPEND UGRASP_CONFIG_TABLE "set(_ugrasp_packages ${config_packages})")
install(TARGETS ugrasp EXPORT ugrasp-targets)
install(EXPORT ugrasp-targets NAMESPACE ugrasp:: FILE ugrasp-targets.cmake DESTINATION ${cmake_dir})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ugraspConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/ugraspConfig.cmake
                              INSTALL_DESTINATION ${cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ugraspConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ugraspConfig.cmake ${PROJECT_BINARY_DIR}/ugraspConfigVersion.cmake
        DESTINATION ${cmake_dir})

# pkg-config, for users outside CMake (nanoflann's habit): ugrasp-NAME.pc per component (its
# library, its component dependencies as Requires, its own packages' -l flags), ugrasp.pc the
# umbrella requiring them all.
set(UGRASP_PC_REQUIRES_ALL "")
foreach(c IN LISTS UGRASP_COMPONENTS)
  set(UGRASP_PC_NAME ${c})
  get_target_property(type ugrasp_${c} TYPE)
  set(UGRASP_PC_LIBS "")
  if(type STREQUAL "STATIC_LIBRARY")
    set(UGRASP_PC_LIBS "-L\${libdir} -lugrasp_${c}")
  endif()
  get_property(pkgs GLOBAL PROPERTY UGRASP_COMPONENT_PACKAGES_${c})
  foreach(p IN LISTS pkgs)
    get_property(flags GLOBAL PROPERTY UGRASP_PACKAGE_PC_LIBS_${p})
    if(flags)
      list(JOIN flags " " flags)
      string(APPEND UGRASP_PC_LIBS " ${flags}")
    endif()
  endforeach()
  string(STRIP "${UGRASP_PC_LIBS}" UGRASP_PC_LIBS)
  # Cflags: the include directories of the public external dependencies (Eigen's, for core).
  set(UGRASP_PC_CFLAGS "")
  if(c STREQUAL "core")
    set(UGRASP_PC_CFLAGS "-I\${includedir} -std=c++20")
  endif()
  get_property(public_deps GLOBAL PROPERTY UGRASP_COMPONENT_PUBLIC_DEPS_${c})
  foreach(t IN LISTS public_deps)
    get_target_property(dirs ${t} INTERFACE_INCLUDE_DIRECTORIES)
    foreach(dir IN LISTS dirs)
      if(dir AND NOT dir MATCHES "^\\$<|-NOTFOUND$" AND NOT dir STREQUAL "/usr/include")
        string(APPEND UGRASP_PC_CFLAGS " -I${dir}")
      endif()
    endforeach()
  endforeach()
  string(STRIP "${UGRASP_PC_CFLAGS}" UGRASP_PC_CFLAGS)
  get_property(deps GLOBAL PROPERTY UGRASP_COMPONENT_DEPS_${c})
  list(TRANSFORM deps PREPEND ugrasp-)
  list(JOIN deps " " UGRASP_PC_REQUIRES)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/ugrasp-component.pc.in
                 ${PROJECT_BINARY_DIR}/pkgconfig/ugrasp-${c}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/pkgconfig/ugrasp-${c}.pc
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
  string(APPEND UGRASP_PC_REQUIRES_ALL " ugrasp-${c}")
endforeach()
string(STRIP "${UGRASP_PC_REQUIRES_ALL}" UGRASP_PC_REQUIRES_ALL)
configure_file(${PROJECT_SOURCE_DIR}/cmake/ugrasp.pc.in ${PROJECT_BINARY_DIR}/pkgconfig/ugrasp.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/pkgconfig/ugrasp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ugrasp)
