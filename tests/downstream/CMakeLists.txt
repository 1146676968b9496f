# A consumer project: proves the *installed* package works with find_package (OMPL's cmake_export).
cmake_minimum_required(VERSION 3.25)
project(ugrasp_downstream LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
option(UGRASP_WERROR "Warnings as errors" OFF)

find_package(ugrasp 0.1 CONFIG REQUIRED)

add_executable(ugrasp_downstream main.cpp)
target_link_libraries(ugrasp_downstream PRIVATE ugrasp::ugrasp)
target_compile_options(ugrasp_downstream PRIVATE -Wall -Wextra $<$<BOOL:${UGRASP_WERROR}>:-Werror>)
