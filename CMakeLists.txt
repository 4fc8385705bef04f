cmake_minimum_required(VERSION 3.25)
project(rovernav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(ROVERNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROVERNAV_BENCHMARKS "Build the Google Benchmark programs in tests/bench" OFF)
option(ROVERNAV_TESTS "Build the GoogleTest suites" ON)
option(ROVERNAV_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; scripts/fuzz)" OFF)
option(ROVERNAV_PCH "Share precompiled headers between the modules and between the suites (cmake/RovernavModule.cmake)" OFF)

add_compile_options(-Wall -Wextra)
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # In a unity batch GCC takes each included .cpp for a header, and -Wsubobject-linkage (a header's
  # type using the anonymous namespace) then fires on every pimpl of a file-local type.
  add_compile_options(-Wno-subobject-linkage)
endif()
if(ROVERNAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Position-dependent executables: a PIE of this build carries 1.8 million relative relocations
  # (the sanitizers' metadata), which the loader applied at every start of the binary, a third of
  # the 0.45 s that each of the suites' several hundred runs of `rovernav` took before its work.
  add_link_options(-no-pie)
  # Line tables only (-g1): sanitizer reports keep function and file:line frames, while objects and
  # links of the ASan build shrink (docs/development.md has the build times). -g for a debugger.
  set(ROVERNAV_SANITIZE_DEBUG_INFO "-g1" CACHE STRING "Debug-info flag of the sanitizer build (e.g. -g1, -g)")
  add_compile_options(${ROVERNAV_SANITIZE_DEBUG_INFO})  # after CMAKE_CXX_FLAGS_<CONFIG>'s -g, so it wins
  # GCC: -O1, AddressSanitizer's recommended level, over the build type's -O2, for the build is
  # most of scripts/test (docs/development.md). clang (scripts/test's compiler) compiles -O2 in the
  # same time as -O1, and its -O1 leaves Eigen's small accessors as calls: -O2 runs the suite in
  # 220 s instead of 255 s. Sources with their own -O3 (the sweep kernels) keep it.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(default_optimization "-O2")
  else()
    set(default_optimization "-O1")
  endif()
  set(ROVERNAV_SANITIZE_OPTIMIZATION "${default_optimization}" CACHE STRING
      "Optimization flag of the sanitizer build (empty: the build type's)")
  add_compile_options(${ROVERNAV_SANITIZE_OPTIMIZATION})
  # The test suites' own sources (rovernav_test) compile at -O0 there: about 40 % of the build's compile
  # time, little of the suite's run time, which the modules' code spends (docs/development.md).
  set(ROVERNAV_SANITIZE_TEST_OPTIMIZATION "-O0" CACHE STRING "Optimization flag of the test suites' sources in the sanitizer build")
endif()
if(ROVERNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROVERNAV_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Every module built here is instrumented, so the fuzzers see coverage of the parsers they call.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
# lld links the ~15 executables (each with the whole static stack) several times faster than ld.bfd.
option(ROVERNAV_USE_LLD "Link with lld when the compiler accepts -fuse-ld=lld" ON)
if(ROVERNAV_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=lld ROVERNAV_HAVE_LLD)
  if(ROVERNAV_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake /usr/share/cmake/geographiclib)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d flann)
find_package(Ceres REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(GeographicLib REQUIRED)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  target_include_directories(GeographicLib::GeographicLib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(GeographicLib::GeographicLib INTERFACE ${GeographicLib_LIBRARIES})
endif()
find_package(GDAL REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(LibXml2 REQUIRED)  # PDS4 labels (src/io/pds4_label.cpp); pkg-config's libxml-2.0
find_package(flann REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of stored products (src/core/sha256.cpp)
find_package(Threads REQUIRED)

include(RovernavModule)

if(ROVERNAV_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(ROVERNAV_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Modules, bottom to top (docs/architecture.md). A module links only to those listed before it.
set(ROVERNAV_MODULES core plot geometry store io features stereo vo hazard roi localize sim eval pipeline)
# For working on a few modules while others are mid-edit: -DROVERNAV_ONLY="core;geometry;store"
# configures just those (and their tests), without the CLI.
set(ROVERNAV_ONLY "" CACHE STRING "Configure only these modules (developer aid; empty = all)")
if(ROVERNAV_ONLY)
  set(ROVERNAV_MODULES ${ROVERNAV_ONLY})
endif()
set(ROVERNAV_SKIP "" CACHE STRING "Leave these modules out (developer aid while one is mid-edit)")
list(REMOVE_ITEM ROVERNAV_MODULES ${ROVERNAV_SKIP})
foreach(module IN LISTS ROVERNAV_MODULES)
  if(EXISTS ${CMAKE_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()
if(NOT ROVERNAV_ONLY)
  add_subdirectory(fpga_model)
  add_subdirectory(cli)
endif()

# Each module's direct links, for scripts/check-layering (the include check and the dependency
# table of docs/architecture.md), one line each: target|source folder|PUBLIC links|PRIVATE links.
get_property(module_targets GLOBAL PROPERTY ROVERNAV_MODULE_TARGETS)
if(TARGET rovernav)
  set_property(TARGET rovernav PROPERTY ROVERNAV_MODULE_DIR ${CMAKE_SOURCE_DIR}/cli)
  list(APPEND module_targets rovernav)
endif()
set(module_links "")
foreach(target IN LISTS module_targets)
  get_target_property(dir ${target} ROVERNAV_MODULE_DIR)
  get_target_property(all ${target} LINK_LIBRARIES)
  get_target_property(interface ${target} INTERFACE_LINK_LIBRARIES)
  set(public "")
  set(private "")
  foreach(lib IN LISTS all)
    if(lib IN_LIST interface)
      list(APPEND public ${lib})
    else()
      list(APPEND private ${lib})
    endif()
  endforeach()
  string(APPEND module_links "${target}|${dir}|${public}|${private}\n")
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/module_links.txt "${module_links}")

if(ROVERNAV_TESTS)
  add_subdirectory(tests)
  add_test(NAME layering COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-layering ${CMAKE_BINARY_DIR})
  # The check fails on a missing link: the same graph without vo's link to core (vo's sources
  # include core/error.h).
  string(REGEX REPLACE "(rovernav_vo\\|[^\n]*)rovernav_core;" "\\1" broken_links "${module_links}")
  file(WRITE ${CMAKE_BINARY_DIR}/layering-broken/module_links.txt "${broken_links}")
  add_test(NAME layering_refuses_a_missing_link
           COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-layering ${CMAKE_BINARY_DIR}/layering-broken)
  set_tests_properties(layering_refuses_a_missing_link PROPERTIES
    PASS_REGULAR_EXPRESSION "src/vo/[a-z_]+\\.cpp includes \"core/error\\.h\" but vo does not link core")
endif()
if(ROVERNAV_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ROVERNAV_BENCHMARKS AND EXISTS ${CMAKE_SOURCE_DIR}/tests/bench/CMakeLists.txt)
  add_subdirectory(tests/bench)
endif()
