# libFuzzer targets (docs/development.md, "Fuzzing"); scripts/fuzz configures them with
# -DROVERNAV_FUZZ=ON and only the modules they need. The parsers' modules are compiled with
# coverage instrumentation (the top-level CMakeLists.txt adds it under ROVERNAV_FUZZ); the targets
# add libFuzzer's main.
set(ROVERNAV_FUZZ_TARGETS
  fuzz_manifest:rovernav_io
  fuzz_kitti:rovernav_io
  fuzz_middlebury:rovernav_stereo
  fuzz_blob:rovernav_store
  fuzz_label:rovernav_io
  fuzz_product:rovernav_io)
foreach(entry IN LISTS ROVERNAV_FUZZ_TARGETS)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 target)
  list(GET parts 1 module)
  add_executable(${target} ${target}.cpp)
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${target} PRIVATE ${module} rovernav_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The seed corpus's generator (not a fuzzer): scripts/fuzz --make-corpus rewrites tests/fuzz/corpus.
add_executable(make_corpus make_corpus.cpp)
target_include_directories(make_corpus PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(make_corpus PRIVATE rovernav_io rovernav_store rovernav_stereo rovernav_core)
