# libFuzzer targets (DECOTUNE_FUZZ=ON, clang only): the preset loader and the command line.
# docs/reliability.md says how to build and run them and what they found.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DECOTUNE_FUZZ needs clang (libFuzzer): configure with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()

# Coverage instrumentation and the sanitizers on every library the targets reach, so the
# fuzzer sees their branches and a memory error or undefined behaviour in them is a crash.
set(DECOTUNE_FUZZ_SANITIZERS address,undefined)
set(DECOTUNE_FUZZ_FLAGS -fsanitize=${DECOTUNE_FUZZ_SANITIZERS} -fno-sanitize-recover=all
                        -fno-omit-frame-pointer -g)
foreach(lib IN ITEMS decotune_engine decotune_analysis decotune_tuning decotune_presets
                     decotune_workbench decotune_qt decotune_cli)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${DECOTUNE_FUZZ_FLAGS})
endforeach()

# decotune_add_fuzzer(<name> <source> <libraries...>): the target fuzz_<name>, and a short
# CTest run of it (2000 mutations from the committed corpus fuzz/corpus/<name>; new inputs go
# to the build folder, never into the source tree).
function(decotune_add_fuzzer name source)
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${DECOTUNE_FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${DECOTUNE_FUZZ_FLAGS})
  decotune_warnings(fuzz_${name})
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/corpus-new/${name})
  file(MAKE_DIRECTORY ${scratch})
  add_test(NAME fuzz_${name}
           COMMAND fuzz_${name} -runs=2000 -seed=1 -timeout=20 ${scratch}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_${name} PROPERTIES TIMEOUT 600 ${DECOTUNE_SANITIZER_TEST_PROPERTIES})
endfunction()

decotune_add_fuzzer(presets fuzz_presets.cpp decotune::presets)
decotune_add_fuzzer(cli fuzz_cli.cpp decotune_cli)
