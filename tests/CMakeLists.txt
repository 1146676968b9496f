# One test executable per stage folder (tests/<stage>/*.cpp -> ugrasp_test_<stage>), so a stage's
# tests build and run on their own: `cmake --build build --target ugrasp_test_shape`.
find_package(GTest REQUIRED)
include(GoogleTest)

# Tests find bundled and generated data through these definitions.
set(UGRASP_TEST_DEFS UGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" UGRASP_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                     UGRASP_CLI="$<TARGET_FILE:ugrasp_cli>")

if(UGRASP_BUILD_TESTS)
  file(GLOB stage_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
  foreach(dir IN LISTS stage_dirs)
    get_filename_component(stage ${dir} NAME)
    # downstream*: consumer projects built against the installed package (.ci/run), not tests here.
    if(NOT IS_DIRECTORY ${dir} OR stage STREQUAL "benchmarks" OR stage MATCHES "^downstream"
       OR stage STREQUAL "common" OR stage STREQUAL "fuzz")
      continue()
    endif()
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(NOT srcs)
      continue()
    endif()
    add_executable(ugrasp_test_${stage} ${srcs})
    target_include_directories(ugrasp_test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(ugrasp_test_${stage} PRIVATE ugrasp::ugrasp GTest::gtest_main GTest::gmock
                                                       nlohmann_json::nlohmann_json ugrasp_warnings)
    target_compile_definitions(ugrasp_test_${stage} PRIVATE ${UGRASP_TEST_DEFS})
    if(stage STREQUAL "io" OR stage STREQUAL "cli")
      # Their tests write PCD DATA binary_compressed files with lzf_compress.
      target_link_libraries(ugrasp_test_${stage} PRIVATE liblzf::liblzf)
    endif()
    set_target_properties(ugrasp_test_${stage} PROPERTIES UNITY_BUILD ${UGRASP_UNITY_BUILD}
                                                          UNITY_BUILD_BATCH_SIZE 4)
    # The code these tests run is in the libraries, compiled -O3 (the four shapes' estimate in
    # src/estimate/explicit_instantiations.cpp); -O3 on the test bodies costs a third more compile
    # time. The shape and estimate tests run header-only queries and likelihoods in their own
    # loops (18 % more CPU at -O1, measured) and keep the build type's flags.
    if(UGRASP_TESTS_O1 AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT stage MATCHES "^(shape|estimate)$")
      target_compile_options(ugrasp_test_${stage} PRIVATE -O1)
    endif()
    if(UGRASP_BUILD_APPS)
      add_dependencies(ugrasp_test_${stage} ugrasp_cli)
    endif()
    gtest_discover_tests(ugrasp_test_${stage} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${stage})
  endforeach()
endif()

# The parsers' fuzz targets (tests/fuzz/fuzz_*.cpp, docs/hardening.md "Fuzzing"). With
# UGRASP_FUZZ (clang) each is a libFuzzer program; otherwise each is linked with a replay driver.
# Either way its seed corpus, tests/fuzz/corpus/<target>/, runs as a test (under the sanitizers
# too); a libFuzzer program replays it with -runs=0 (each input once, no mutation).
if(UGRASP_BUILD_TESTS OR UGRASP_FUZZ)
  file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(src IN LISTS fuzz_srcs)
    get_filename_component(name ${src} NAME_WE)
    set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
    if(UGRASP_FUZZ)
      add_executable(ugrasp_${name} ${src})
      target_link_options(ugrasp_${name} PRIVATE -fsanitize=fuzzer)
      set(replay_args -runs=0 ${corpus})
    else()
      add_executable(ugrasp_${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp)
      set(replay_args ${corpus})
    endif()
    if(UGRASP_BUILD_TESTS)
      add_test(NAME Fuzz.${name}_corpus COMMAND ugrasp_${name} ${replay_args})
      # A declared size too large to allocate (a 48 GB calibration matrix) makes malloc return
      # null, as it does without ASan, where OpenCV then throws; ASan would abort instead.
      set_tests_properties(Fuzz.${name}_corpus PROPERTIES LABELS fuzz
                           ENVIRONMENT "ASAN_OPTIONS=allocator_may_return_null=1:detect_leaks=1")
    endif()
    target_link_libraries(ugrasp_${name} PRIVATE ugrasp::ugrasp ugrasp_warnings)
    target_compile_definitions(ugrasp_${name} PRIVATE UGRASP_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  endforeach()
  # The grasps.json reader is the command line's (apps/ugrasp/grasps_file.cpp), compiled in here.
  if(TARGET ugrasp_fuzz_grasps)
    target_sources(ugrasp_fuzz_grasps PRIVATE ${PROJECT_SOURCE_DIR}/apps/ugrasp/grasps_file.cpp)
    target_include_directories(ugrasp_fuzz_grasps PRIVATE ${PROJECT_SOURCE_DIR}/apps/ugrasp)
  endif()
endif()

if(UGRASP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/bench_*.cpp)
  foreach(src IN LISTS bench_srcs)
    get_filename_component(name ${src} NAME_WE)
    add_executable(ugrasp_${name} ${src})
    target_include_directories(ugrasp_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(ugrasp_${name} PRIVATE ugrasp::ugrasp benchmark::benchmark ugrasp_warnings)
    target_compile_definitions(ugrasp_${name} PRIVATE ${UGRASP_TEST_DEFS})
  endforeach()
endif()
