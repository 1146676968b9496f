# A consumer of the pose-estimation stage alone: find_package(ugrasp COMPONENTS estimate) and
# ugrasp::estimate only. .ci/check_link_deps builds it with OpenCV, OMPL and assimp made
# unfindable and checks that none of them is on its link line.
cmake_minimum_required(VERSION 3.25)
project(ugrasp_downstream_estimate LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
option(UGRASP_WERROR "Warnings as errors" OFF)

find_package(ugrasp 0.1 CONFIG REQUIRED COMPONENTS estimate)

add_executable(ugrasp_downstream_estimate main.cpp)
target_link_libraries(ugrasp_downstream_estimate PRIVATE ugrasp::estimate)
target_compile_options(ugrasp_downstream_estimate PRIVATE -Wall -Wextra
                                                          $<$<BOOL:${UGRASP_WERROR}>:-Werror>)
