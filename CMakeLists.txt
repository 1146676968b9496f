cmake_minimum_required(VERSION 3.25)
project(ugrasp VERSION 0.1.0 DESCRIPTION "Grasp planning robust to object pose uncertainty" LANGUAGES C CXX)

# C is enabled for Debian CMake package configurations that probe a C compiler.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(UGRASP_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(UGRASP_TOP_LEVEL ON)
endif()

option(UGRASP_BUILD_TESTS "Build the unit tests" ${UGRASP_TOP_LEVEL})
option(UGRASP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${UGRASP_TOP_LEVEL})
option(UGRASP_BUILD_APPS "Build the ugrasp command line" ON)
option(UGRASP_INSTALL "Generate install rules" ${UGRASP_TOP_LEVEL})
option(UGRASP_WERROR "Treat warnings as errors (CI)" OFF)
option(UGRASP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(UGRASP_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(UGRASP_FUZZ "Build the parsers' libFuzzer targets (clang; tests/fuzz)" OFF)
# Unity (jumbo) sources for the command line and the test programs: each of their files includes
# CLI11 or GoogleTest, json and the stage headers, and parsing those dominated their build.
option(UGRASP_UNITY_BUILD "Compile the command line and the tests as unity sources" ON)
option(UGRASP_TESTS_O1 "Compile the test programs (not the libraries or benchmarks) at -O1 in Release" ON)

find_program(UGRASP_CCACHE ccache)
if(UGRASP_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${UGRASP_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(UgraspDependencies)
include(UgraspComponents)

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/ugrasp/version.hpp @ONLY)

# Library components, one per pipeline stage (see docs/architecture.md).
ugrasp_add_component(core PUBLIC_DEPS Eigen3::Eigen Threads::Threads)
ugrasp_add_component(shape DEPS core PRIVATE_DEPS fcl Qhull::qhull_r)
ugrasp_add_component(io DEPS shape PUBLIC_DEPS nlohmann_json::nlohmann_json
                     PRIVATE_DEPS yaml-cpp assimp::assimp liblzf::liblzf)
ugrasp_add_component(synth DEPS shape io)
ugrasp_add_component(estimate DEPS shape PRIVATE_DEPS nlohmann_json::nlohmann_json)
ugrasp_add_component(robot DEPS core PRIVATE_DEPS yaml-cpp)
ugrasp_add_component(grasp DEPS shape robot estimate PRIVATE_DEPS fcl Qhull::qhull_r)
ugrasp_add_component(plan DEPS grasp PRIVATE_DEPS ugrasp_ompl fcl)
ugrasp_add_component(vision DEPS core robot io PRIVATE_DEPS ${OpenCV_LIBS})
ugrasp_add_component(render DEPS core shape robot io vision PRIVATE_DEPS ${OpenCV_LIBS})
ugrasp_add_component(report DEPS shape robot grasp estimate io vision PRIVATE_DEPS ${OpenCV_LIBS})
ugrasp_add_component(eval DEPS shape robot grasp estimate io synth render vision PRIVATE_DEPS ${OpenCV_LIBS})

# The umbrella target users link: ugrasp::ugrasp.
add_library(ugrasp INTERFACE)
target_link_libraries(ugrasp INTERFACE ${UGRASP_COMPONENT_TARGETS})
add_library(ugrasp::ugrasp ALIAS ugrasp)

if(UGRASP_BUILD_APPS)
  add_subdirectory(apps/ugrasp)
endif()

if(UGRASP_BUILD_TESTS OR UGRASP_BUILD_BENCHMARKS OR UGRASP_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()

if(UGRASP_INSTALL)
  include(UgraspInstall)
endif()
