# ugrasp_add_component(NAME [DEPS comp...] [PUBLIC_DEPS target...] [PRIVATE_DEPS target...])
# A component is one pipeline stage: headers in include/ugrasp/NAME, sources in src/NAME. With
# sources it is a static library ugrasp_NAME, otherwise an INTERFACE library. Exported as
# ugrasp::NAME; ugrasp::ugrasp links them all.
#
# Each external target in PUBLIC_DEPS/PRIVATE_DEPS must come from a ugrasp_find_package() call
# (cmake/UgraspDependencies.cmake), which names its package: the component records its component
# dependencies and its packages (global properties UGRASP_COMPONENT_DEPS_NAME,
# UGRASP_COMPONENT_PACKAGES_NAME), from which cmake/UgraspInstall.cmake writes the per-component
# find_dependency() lists of ugraspConfig.cmake and the ugrasp-NAME.pc files. A ugrasp_* helper
# target among the deps (ugrasp_ompl) is installed with the component (UGRASP_COMPONENT_EXTRA_NAME).
set(UGRASP_COMPONENT_TARGETS "" CACHE INTERNAL "")
set_property(GLOBAL PROPERTY UGRASP_COMPONENTS "")
function(ugrasp_add_component name)
  cmake_parse_arguments(ARG "" "" "DEPS;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  set(target ugrasp_${name})
  set(deps "")
  get_property(known GLOBAL PROPERTY UGRASP_COMPONENTS)
  foreach(d IN LISTS ARG_DEPS)
    if(NOT d IN_LIST known)
      message(FATAL_ERROR "ugrasp component ${name}: dependency '${d}' is not a component added before it")
    endif()
    list(APPEND deps ugrasp_${d})
  endforeach()
  set(packages "")
  set(extra "")
  foreach(t IN LISTS ARG_PUBLIC_DEPS ARG_PRIVATE_DEPS)
    get_property(package GLOBAL PROPERTY UGRASP_TARGET_PACKAGE_${t})
    if(NOT package)
      message(FATAL_ERROR "ugrasp component ${name} links '${t}', which no ugrasp_find_package() in "
                          "cmake/UgraspDependencies.cmake names among its TARGETS")
    endif()
    list(APPEND packages ${package})
    if(t MATCHES "^ugrasp_")
      list(APPEND extra ${t})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES packages)
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} PUBLIC ${deps} ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS}
                                           $<BUILD_INTERFACE:ugrasp_warnings>)
    set(scope PUBLIC)
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:include>)
    target_link_libraries(${target} INTERFACE ${deps} ${ARG_PUBLIC_DEPS} ${ARG_PRIVATE_DEPS})
    set(scope INTERFACE)
  endif()
  if(name STREQUAL "core")
    target_include_directories(${target} ${scope} $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
  endif()
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(ugrasp::${name} ALIAS ${target})
  set(UGRASP_COMPONENT_TARGETS ${UGRASP_COMPONENT_TARGETS} ${target} CACHE INTERNAL "")
  set_property(GLOBAL APPEND PROPERTY UGRASP_COMPONENTS ${name})
  set_property(GLOBAL PROPERTY UGRASP_COMPONENT_DEPS_${name} ${ARG_DEPS})
  set_property(GLOBAL PROPERTY UGRASP_COMPONENT_PACKAGES_${name} ${packages})
  set_property(GLOBAL PROPERTY UGRASP_COMPONENT_PUBLIC_DEPS_${name} ${ARG_PUBLIC_DEPS})
  set_property(GLOBAL PROPERTY UGRASP_COMPONENT_EXTRA_${name} ${extra})
endfunction()
