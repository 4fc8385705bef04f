# rovernav_include_root(NAME DIR): the include root of module NAME, a folder of the build tree
# holding only NAME -> DIR (a symlink made at configure time), so that code includes
# "NAME/header.h" and a target sees the headers of exactly the modules it links (docs/architecture.md).
function(rovernav_include_root name dir)
  set(root ${CMAKE_BINARY_DIR}/include/${name})
  file(MAKE_DIRECTORY ${root})
  file(CREATE_LINK ${dir} ${root}/${name} SYMBOLIC)
  set(ROVERNAV_INCLUDE_ROOT ${root} PARENT_SCOPE)
endfunction()

# rovernav_module(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Defines the library target rovernav_NAME, whose sources are in src/NAME, with its own include
# root: code includes "NAME/header.h". Dependencies must point down the module stack; PUBLIC only
# where a public header of NAME includes the dependency's headers (scripts/check-layering).
function(rovernav_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(rovernav_${name} STATIC ${ARG_SOURCES})
  rovernav_include_root(${name} ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(rovernav_${name} PUBLIC ${ROVERNAV_INCLUDE_ROOT})
  target_link_libraries(rovernav_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  rovernav_use_pch(rovernav_${name} module)
  set_property(GLOBAL APPEND PROPERTY ROVERNAV_MODULE_TARGETS rovernav_${name})
  set_property(TARGET rovernav_${name} PROPERTY ROVERNAV_MODULE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

# Precompiled headers (ROVERNAV_PCH; scripts/test turns it on): the standard library, Eigen,
# OpenCV's core and imgproc, nlohmann_json and, for the suites, GoogleTest, parsed once per build
# instead of once per unity batch. The plain builds keep it off, so that they still catch a source
# that forgets an #include.
set(ROVERNAV_PCH_HEADERS
    <algorithm> <array> <cmath> <cstdint> <filesystem> <functional> <map> <memory> <optional> <set>
    <sstream> <string> <unordered_map> <utility> <vector>
    <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <opencv2/core.hpp> <opencv2/imgproc.hpp>)

# rovernav_suite_compile_options(TARGET): the flags of a test suite's own sources.
function(rovernav_suite_compile_options target)
  if(ROVERNAV_SANITIZE AND ROVERNAV_SANITIZE_TEST_OPTIMIZATION)
    target_compile_options(${target} PRIVATE ${ROVERNAV_SANITIZE_TEST_OPTIMIZATION})
  endif()
endfunction()

# rovernav_use_pch(TARGET KIND): TARGET reuses the precompiled header of KIND, "module" or
# "suite" (GCC takes a precompiled header only under the flags that made it, and the suites'
# differ). Only targets that see OpenCV and Eigen use one: those whose direct links, as linked so
# far, include OpenCV or a module from geometry up. Call it after the target's links.
function(rovernav_use_pch target kind)
  if(NOT ROVERNAV_PCH)
    return()
  endif()
  get_target_property(links ${target} LINK_LIBRARIES)
  set(sees_opencv FALSE)
  foreach(dep IN LISTS links)
    if(dep MATCHES "^opencv_" OR (dep MATCHES "^rovernav_" AND NOT dep MATCHES "^rovernav_(core|plot|fpga_model)$"))
      set(sees_opencv TRUE)
    endif()
  endforeach()
  if(NOT sees_opencv)
    return()
  endif()
  set(pch rovernav_pch_${kind})
  if(NOT TARGET ${pch})
    add_library(${pch} OBJECT ${CMAKE_SOURCE_DIR}/cmake/pch.cpp)
    target_link_libraries(${pch} PRIVATE Eigen3::Eigen opencv_core opencv_imgproc nlohmann_json::nlohmann_json)
    set(headers ${ROVERNAV_PCH_HEADERS})
    if(kind STREQUAL "suite")
      target_link_libraries(${pch} PRIVATE GTest::gtest)
      list(APPEND headers <gtest/gtest.h>)
      rovernav_suite_compile_options(${pch})
    endif()
    target_precompile_headers(${pch} PRIVATE ${headers})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      # No build time in the header (ccache's advice), so a cached one matches its sources.
      target_compile_options(${pch} PRIVATE -Xclang -fno-pch-timestamp)
    endif()
  endif()
  target_precompile_headers(${target} REUSE_FROM ${pch})
endfunction()

# rovernav_test(NAME SOURCES ... DEPS ... [SCENES ...] [COSTS ...] [OPTIMIZED]): one GoogleTest executable,
# registered with ctest a test per suite. Tests find ../shared/data through ROVERNAV_SHARED_DATA and
# their scratch space in the build tree; SCENES names the simulated scenes (tests/CMakeLists.txt)
# that ctest writes before its tests.
function(rovernav_test name)
  cmake_parse_arguments(ARG "OPTIMIZED" "" "SOURCES;DEPS;SCENES;COSTS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  # Every suite throws or expects core's errors: core is linked to each (the modules link it PRIVATE).
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} rovernav_core GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  # OPTIMIZED: a suite whose own sources compute (Ceres cost functions, camera-model warps) keeps
  # the modules' optimization; at -O0 those ran 2-3 times longer than they saved in compile time.
  if(ARG_OPTIMIZED)
    rovernav_use_pch(${name} module)
  else()
    rovernav_suite_compile_options(${name})
    rovernav_use_pch(${name} suite)
  endif()
  target_compile_definitions(${name} PRIVATE
    ROVERNAV_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
    ROVERNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # The path only: tests that run the binary rely on the full build (scripts/test) having built it,
  # so that building one module's tests does not rebuild the whole CLI.
  if(TARGET rovernav)
    target_compile_definitions(${name} PRIVATE ROVERNAV_BINARY="$<TARGET_FILE:rovernav>")
  endif()
  # One ctest test per GoogleTest suite, found after each build (tests/common/discover_suites.cmake):
  # a suite's SetUpTestSuite then runs once per ctest run, not once per test.
  set(fixtures "")
  if(ARG_SCENES)
    list(TRANSFORM ARG_SCENES PREPEND scene_ OUTPUT_VARIABLE fixtures)
    list(JOIN fixtures "," fixtures)
  endif()
  # COSTS Suite=SECONDS ...: the suites that run longest, which ctest then starts first; on a clean
  # clone it has no timings of its own, and a long suite started last ran alone at the end.
  list(JOIN ARG_COSTS "," costs)
  set(suites_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_suites.cmake)
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:${name}> -DOUT=${suites_file}
            -DWORKING_DIRECTORY=${CMAKE_CURRENT_BINARY_DIR} -DTIMEOUT=1200 -DFIXTURES=${fixtures} -DCOSTS=${costs}
            -P ${CMAKE_SOURCE_DIR}/tests/common/discover_suites.cmake
    BYPRODUCTS ${suites_file}
    VERBATIM)
  set(include_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_include.cmake)
  file(WRITE ${include_file}
       "if(EXISTS \"${suites_file}\")\n  include(\"${suites_file}\")\nelse()\n  add_test(${name}_NOT_BUILT ${name}_NOT_BUILT)\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${include_file})
endfunction()

# rovernav_test_uses_std_regex(TARGET): GCC 12 at the sanitizer build's -O1 warns inside
# libstdc++'s <regex> (std::function members "may be used uninitialized", a false positive); the
# suites that use std::regex turn that warning off, and only in that build.
function(rovernav_test_uses_std_regex target)
  if(ROVERNAV_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endfunction()
