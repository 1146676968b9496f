# Every dependency comes from Debian 12's packages (see .ci/setup and docs/design.md "Dependencies").
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(ccd REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Qhull REQUIRED)
find_package(ompl REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
if(UGRASP_BUILD_APPS)
  find_package(CLI11 REQUIRED)
endif()

# OMPL 1.5.2 exports no imported target, only variables: wrap them once here.
if(NOT TARGET ugrasp_ompl)
  add_library(ugrasp_ompl INTERFACE)
  target_include_directories(ugrasp_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(ugrasp_ompl INTERFACE ${OMPL_LIBRARIES})
endif()

if(UGRASP_WITH_PCL)
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)  # PCL's optional VTK dependency breaks generation (docs/design.md "Dependencies")
  find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search registration)
endif()

# Warnings: on everywhere, errors in CI.
add_library(ugrasp_warnings INTERFACE)
target_compile_options(ugrasp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                                 $<$<BOOL:${UGRASP_WERROR}>:-Werror>)
if(UGRASP_SANITIZE)
  target_compile_options(ugrasp_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(ugrasp_warnings INTERFACE -fsanitize=address,undefined)
endif()
