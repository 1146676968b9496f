# Every dependency comes from Debian 12's packages (see .ci/setup and docs/design.md "Dependencies").
#
# ugrasp_find_package(<Package> [FIND args...] TARGETS target... [PC_LIBS flag...])
# find_package(<Package> args... REQUIRED), and records which package provides each of TARGETS.
# This table is the one place that says what a component needs: ugrasp_add_component maps the
# targets a component links to these packages, the installed ugraspConfig.cmake find_dependency()s
# only the packages of the components asked for, and each ugrasp-<component>.pc lists PC_LIBS of
# its own packages (as -l flags: fcl's and eigen's .pc files add -std=c++11, which would override
# C++20).
set_property(GLOBAL PROPERTY UGRASP_PACKAGES "")
macro(ugrasp_find_package _ugrasp_package)
  cmake_parse_arguments(_ugrasp_fp "" "" "FIND;TARGETS;PC_LIBS" ${ARGN})
  find_package(${_ugrasp_package} ${_ugrasp_fp_FIND} REQUIRED)
  set_property(GLOBAL APPEND PROPERTY UGRASP_PACKAGES ${_ugrasp_package})
  set_property(GLOBAL PROPERTY UGRASP_PACKAGE_FIND_${_ugrasp_package} ${_ugrasp_fp_FIND})
  set_property(GLOBAL PROPERTY UGRASP_PACKAGE_PC_LIBS_${_ugrasp_package} ${_ugrasp_fp_PC_LIBS})
  foreach(_ugrasp_t IN LISTS _ugrasp_fp_TARGETS)
    set_property(GLOBAL PROPERTY UGRASP_TARGET_PACKAGE_${_ugrasp_t} ${_ugrasp_package})
  endforeach()
endmacro()

ugrasp_find_package(Eigen3 FIND 3.3 NO_MODULE TARGETS Eigen3::Eigen)
ugrasp_find_package(Threads TARGETS Threads::Threads PC_LIBS -lpthread)
find_package(ccd REQUIRED)  # fcl's own config finds it again for users
ugrasp_find_package(fcl FIND 0.7 TARGETS fcl PC_LIBS -lfcl -lccd -loctomap -loctomath)
ugrasp_find_package(assimp TARGETS assimp::assimp PC_LIBS -lassimp)
ugrasp_find_package(yaml-cpp FIND 0.7 TARGETS yaml-cpp PC_LIBS -lyaml-cpp)
ugrasp_find_package(nlohmann_json FIND 3.10 TARGETS nlohmann_json::nlohmann_json)
ugrasp_find_package(Qhull TARGETS Qhull::qhull_r PC_LIBS -lqhull_r)
# The io component reads PCD DATA binary_compressed with liblzf (Debian liblzf-dev).
ugrasp_find_package(liblzf TARGETS liblzf::liblzf PC_LIBS -llzf)
# The plan stage needs OMPL (and the boost libraries it links), the vision stage OpenCV.
ugrasp_find_package(ompl TARGETS ugrasp_ompl
                    PC_LIBS -lompl -lboost_serialization -lboost_filesystem -lboost_system)
ugrasp_find_package(OpenCV FIND 4 COMPONENTS core imgproc imgcodecs features2d calib3d
                    TARGETS opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d opencv_calib3d
                    PC_LIBS -lopencv_calib3d -lopencv_features2d -lopencv_imgcodecs -lopencv_imgproc
                            -lopencv_flann -lopencv_core)
if(UGRASP_BUILD_APPS)
  find_package(CLI11 REQUIRED)
endif()

# OMPL 1.5.2 exports no imported target, only variables: wrap them once here (installed with the
# plan component, which links it).
if(NOT TARGET ugrasp_ompl)
  add_library(ugrasp_ompl INTERFACE)
  target_include_directories(ugrasp_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(ugrasp_ompl INTERFACE ${OMPL_LIBRARIES})
endif()

# Warnings: on everywhere, errors in CI.
add_library(ugrasp_warnings INTERFACE)
target_compile_options(ugrasp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                 $<$<BOOL:${UGRASP_WERROR}>:-Werror>)
if(UGRASP_SANITIZE)
  # UBSan without its alignment and null checks: they double the build (a test source: 152 s of
  # CPU with them, 78 s without; ASan alone 51 s) and the build already catches both another way:
  # a null dereference is a SEGV ASan reports with its stack, and Eigen's own assertions (on in
  # .ci/run's sanitizer build: -O1 -g1, no NDEBUG) catch a misaligned fixed-size object.
  target_compile_options(ugrasp_warnings INTERFACE -fsanitize=address,undefined
                                                   -fno-sanitize=alignment,null -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(ugrasp_warnings INTERFACE -fsanitize=address,undefined
                                                -fno-sanitize=alignment,null)
endif()
if(UGRASP_FUZZ AND UGRASP_SANITIZE)
  # One clang build for the unit tests and the fuzzers (.ci/run's sanitizer stage): the sanitizer
  # set above, plus libFuzzer's coverage in every library; the tests link the sanitizer runtimes,
  # whose default coverage callbacks do nothing.
  target_compile_options(ugrasp_warnings INTERFACE -fsanitize=fuzzer-no-link)
elseif(UGRASP_FUZZ)
  # Coverage for libFuzzer in every library, ASan + UBSan to turn memory errors into findings.
  target_compile_options(ugrasp_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                   -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(ugrasp_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(UGRASP_SANITIZE_THREAD)
  if(UGRASP_SANITIZE)
    message(FATAL_ERROR "UGRASP_SANITIZE_THREAD and UGRASP_SANITIZE exclude each other (TSan cannot run with ASan)")
  endif()
  target_compile_options(ugrasp_warnings INTERFACE -fsanitize=thread)
  target_link_options(ugrasp_warnings INTERFACE -fsanitize=thread)
endif()
