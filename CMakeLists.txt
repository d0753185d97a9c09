cmake_minimum_required(VERSION 3.25)
project(tiro VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra)

option(TIRO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TIRO_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TIRO_SANITIZE "Instrument everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TIRO_FUZZ "Build the libFuzzer harnesses in tests/fuzz (needs clang)" OFF)
# The Python module needs position-independent static libraries, and cannot be loaded into an
# uninstrumented python3 when built with the sanitizers.
if(TIRO_SANITIZE OR TIRO_FUZZ)
  set(TIRO_PYTHON_DEFAULT OFF)
else()
  set(TIRO_PYTHON_DEFAULT ON)
endif()
option(TIRO_BUILD_PYTHON "Build the `tiro` Python module (pybind11) into build/python" ${TIRO_PYTHON_DEFAULT})
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

if(TIRO_SANITIZE OR TIRO_FUZZ)
  # UB is an error, not a warning, so a sanitizer finding fails the test or the fuzz run.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TIRO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TIRO_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(DEFLATE REQUIRED IMPORTED_TARGET libdeflate)
# ROS 2 bags: MCAP chunks (zstd, lz4, CRC-32 from zlib) and rosbag2's SQLite storage.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
find_package(SQLite3 REQUIRED)

# Estimation core: no file I/O, only Eigen and nanoflann.
file(GLOB TIRO_CORE_SRC CONFIGURE_DEPENDS src/tiro/core/*.cpp)
add_library(tiro_core STATIC ${TIRO_CORE_SRC})
target_include_directories(tiro_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                                            $<INSTALL_INTERFACE:include>)
target_link_libraries(tiro_core PUBLIC Eigen3::Eigen nanoflann::nanoflann)

# Baselines the paper compares against (CFEAR-3, ORORA with ORB and robust estimators). They use
# the core's building blocks; the core knows nothing of them.
file(GLOB TIRO_BASELINES_SRC CONFIGURE_DEPENDS src/tiro/baselines/*.cpp)
add_library(tiro_baselines STATIC ${TIRO_BASELINES_SRC})
target_link_libraries(tiro_baselines PUBLIC tiro_core)

# Readers, writers and configuration.
file(GLOB TIRO_IO_SRC CONFIGURE_DEPENDS src/tiro/io/*.cpp)
add_library(tiro_io STATIC ${TIRO_IO_SRC})
target_link_libraries(tiro_io PUBLIC tiro_core tiro_baselines PkgConfig::DEFLATE yaml-cpp nlohmann_json::nlohmann_json
                      PRIVATE PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB SQLite::SQLite3)

# Metrics (FoMo RTE, KITTI, APE), independent of the estimator.
file(GLOB TIRO_EVAL_SRC CONFIGURE_DEPENDS src/tiro/eval/*.cpp)
add_library(tiro_eval STATIC ${TIRO_EVAL_SRC})
target_link_libraries(tiro_eval PUBLIC tiro_core)

# Simulator: a scan/IMU source like the readers.
file(GLOB TIRO_SIM_SRC CONFIGURE_DEPENDS src/tiro/sim/*.cpp)
add_library(tiro_sim STATIC ${TIRO_SIM_SRC})
target_link_libraries(tiro_sim PUBLIC tiro_core tiro_io)

# The run driver (source -> method -> run folder, decode-ahead, skip policy), shared by the CLI
# and the tests.
add_library(tiro_run STATIC src/cli/pipeline.cpp src/cli/report_json.cpp src/cli/imu_offset.cpp)
target_include_directories(tiro_run PUBLIC src/cli)
target_link_libraries(tiro_run PUBLIC tiro_core tiro_baselines tiro_io tiro_eval Threads::Threads)

file(GLOB TIRO_CLI_SRC CONFIGURE_DEPENDS src/cli/*.cpp)
list(REMOVE_ITEM TIRO_CLI_SRC ${CMAKE_SOURCE_DIR}/src/cli/pipeline.cpp
     ${CMAKE_SOURCE_DIR}/src/cli/report_json.cpp ${CMAKE_SOURCE_DIR}/src/cli/imu_offset.cpp)
add_executable(tiro ${TIRO_CLI_SRC})
target_link_libraries(tiro PRIVATE tiro_run tiro_core tiro_io tiro_eval tiro_sim CLI11::CLI11 Threads::Threads)
target_compile_definitions(tiro PRIVATE TIRO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(TIRO_BUILD_PYTHON)
  # Debian's python3 (the one with python3-numpy), whatever python3 is first on PATH.
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "python3 the module is built for")
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)
  # NO_EXTRAS: no LTO (it only slows the build of one thin binding file).
  pybind11_add_module(tiro_python MODULE NO_EXTRAS python/tiro_module.cpp)
  set_target_properties(tiro_python PROPERTIES OUTPUT_NAME tiro
                                               LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
  target_link_libraries(tiro_python PRIVATE tiro_run tiro_core tiro_io tiro_eval)
  target_compile_definitions(tiro_python PRIVATE TIRO_VERSION="${PROJECT_VERSION}")
endif()

# `cmake --install build --prefix P` installs the headers, the libraries, the tiro program and a
# CMake package: find_package(tiro) gives tiro::core, tiro::baselines, tiro::io, tiro::eval and
# tiro::sim (static libraries; tiroConfig.cmake finds their Debian dependencies).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
foreach(lib core baselines io eval sim)
  set_target_properties(tiro_${lib} PROPERTIES EXPORT_NAME ${lib})
endforeach()
install(TARGETS tiro_core tiro_baselines tiro_io tiro_eval tiro_sim EXPORT tiroTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS tiro RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY src/tiro DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(EXPORT tiroTargets NAMESPACE tiro:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tiro)
configure_package_config_file(cmake/tiroConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/tiroConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tiro)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tiroConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tiroConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/tiroConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tiro)

if(TIRO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB TIRO_TEST_SRC CONFIGURE_DEPENDS tests/*.cpp)
  add_executable(tiro_tests ${TIRO_TEST_SRC})
  target_link_libraries(tiro_tests PRIVATE tiro_run tiro_core tiro_io tiro_eval tiro_sim PNG::PNG SQLite::SQLite3 GTest::gtest GTest::gtest_main)
  target_compile_definitions(tiro_tests PRIVATE
    TIRO_BINARY="$<TARGET_FILE:tiro>"
    TIRO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(tiro_tests tiro)
  include(GoogleTest)
  gtest_discover_tests(tiro_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
                                         ${CMAKE_SOURCE_DIR}/tests/scratch_disk_locks.cmake)
  add_test(NAME bench_quick COMMAND bash ${CMAKE_SOURCE_DIR}/tests/bench_quick_check.sh $<TARGET_FILE:tiro>
                                    ${CMAKE_BINARY_DIR}/bench_quick)
  set_tests_properties(bench_quick PROPERTIES TIMEOUT 2400)
  # Installs into a scratch prefix, then configures, builds and runs tests/consumer against it.
  # Not in the sanitizer build: its instrumented libraries need an instrumented consumer.
  if(NOT TIRO_SANITIZE AND NOT TIRO_FUZZ)
    add_test(NAME install_consumer
             COMMAND bash ${CMAKE_SOURCE_DIR}/tests/consumer/check_install.sh ${CMAKE_BINARY_DIR}
                     ${CMAKE_BINARY_DIR}/install_check)
    set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
  endif()
  if(TIRO_BUILD_PYTHON)
    add_test(NAME python_pytest
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                     --basetemp=${CMAKE_BINARY_DIR}/pytest_tmp ${CMAKE_SOURCE_DIR}/tests/python)
    set_tests_properties(python_pytest PROPERTIES TIMEOUT 900 RESOURCE_LOCK scratch_disk ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;TIRO_BINARY=$<TARGET_FILE:tiro>;TIRO_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endif()
endif()

if(TIRO_FUZZ)
  # One harness per parser, seeded by scripts/fuzz.sh from the fixtures and from `tiro sim`.
  foreach(harness polar_png cdr imu_csv trajectory transforms_json config_yaml rosbag ros2_messages
                  dataset_text)
    add_executable(fuzz_${harness} tests/fuzz/fuzz_${harness}.cpp)
    target_link_libraries(fuzz_${harness} PRIVATE tiro_io)
    target_link_options(fuzz_${harness} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(TIRO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB TIRO_BENCH_SRC CONFIGURE_DEPENDS bench/*.cpp)
  add_executable(tiro_benchmarks ${TIRO_BENCH_SRC})
  target_link_libraries(tiro_benchmarks PRIVATE tiro_core tiro_io tiro_eval tiro_sim PNG::PNG benchmark::benchmark)
  target_compile_definitions(tiro_benchmarks PRIVATE TIRO_FIXTURES_DIR="${CMAKE_SOURCE_DIR}/../shared/fixtures")
endif()
