# One GoogleTest executable per module folder (tests/<module>/CMakeLists.txt).

# Simulated scenes, each written once per ctest run into the build tree by a FIXTURES_SETUP test
# (scene_<name>) and read by the suites that name it: rovernav_test(... SCENES <name>). ctest runs
# every test in its own process, so a scene simulated in a suite's SetUpTestSuite was simulated once
# per test. A FIXTURES_CLEANUP test (scene_<name>_unchanged) fails if a test wrote into it.
set(ROVERNAV_TEST_SCENES ${CMAKE_CURRENT_BINARY_DIR}/scenes)
function(rovernav_scene name)
  list(JOIN ARGN " " command)
  # The command, for a suite binary run by hand to simulate its own copy (shared_scene.h).
  set_property(GLOBAL APPEND PROPERTY ROVERNAV_TEST_SCENE_COMMANDS "${name}=${command}")
  if(NOT TARGET rovernav)
    return()  # ROVERNAV_ONLY builds: the suites simulate their scene themselves (shared_scene.h)
  endif()
  list(JOIN ARGN " " args)
  set(script ${CMAKE_CURRENT_SOURCE_DIR}/common/scene.cmake)
  add_test(NAME scene_${name}
           COMMAND ${CMAKE_COMMAND} -DMODE=setup -DBINARY=$<TARGET_FILE:rovernav> "-DARGS=${args}"
                   -DDIR=${ROVERNAV_TEST_SCENES}/${name} -P ${script})
  add_test(NAME scene_${name}_unchanged COMMAND ${CMAKE_COMMAND} -DMODE=check -DDIR=${ROVERNAV_TEST_SCENES}/${name} -P ${script})
  set_tests_properties(scene_${name} PROPERTIES FIXTURES_SETUP scene_${name} TIMEOUT 600)
  set_tests_properties(scene_${name}_unchanged PROPERTIES FIXTURES_CLEANUP scene_${name})
endfunction()
# The names are those of tests/common/shared_scene.h's callers.
rovernav_scene(tiny simulate --preset tiny --seed 1)
rovernav_scene(tiny_no_orbital simulate --preset tiny --seed 1 --no-orbital)
rovernav_scene(tiny_seed3 simulate --preset tiny --seed 3)
rovernav_scene(tiny_no_navcam simulate --preset tiny --seed 1 --no-navcam)
# rovernav batch's per-sol tasks (tests/cli/batch_test.cpp): 9 LocCam frames, 3 on each of sols 1-3.
rovernav_scene(tiny_sols simulate --preset tiny --seed 1 --no-orbital --no-navcam --no-depth --length-m 4 --frames-per-sol 3)

add_subdirectory(common)
foreach(dir core plot geometry store io features stereo vo hazard roi localize sim eval pipeline fpga_model cli)
  if((ROVERNAV_ONLY AND NOT dir IN_LIST ROVERNAV_ONLY) OR dir IN_LIST ROVERNAV_SKIP)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
# Not a module's suite: the kill harness runs the binary's stages (tests/kill/CMakeLists.txt).
if(NOT ROVERNAV_ONLY)
  add_subdirectory(kill)
endif()
