cmake_minimum_required(VERSION 3.25)
project(decotune VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Design and tuning of decoupled signal correctors and uncertainty observers")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DECOTUNE_BUILD_TESTS "Build the test suite" ON)
option(DECOTUNE_BUILD_BENCH "Build the benchmarks" ON)
option(DECOTUNE_FUZZ "Build the libFuzzer targets under fuzz/ (clang only; docs/reliability.md)" OFF)
option(DECOTUNE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (docs/reliability.md)" OFF)
option(DECOTUNE_WERROR "Treat warnings in decotune's own code as errors (the test script sets it)" OFF)

# ASan + UBSan for every target, the tests included; undefined behaviour stops the program like
# a memory error, so a test cannot pass over it.
# DECOTUNE_SANITIZER_TEST_PROPERTIES is what CTest gives every test under it: LeakSanitizer's
# suppressions (leaks inside system libraries, tests/lsan.supp). One ENVIRONMENT_MODIFICATION
# value, because gtest_discover_tests splits a list value into separate properties, and so that
# a test's own ENVIRONMENT stays its own.
set(DECOTUNE_SANITIZER_TEST_PROPERTIES "")
if(DECOTUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  set(DECOTUNE_SANITIZER_TEST_PROPERTIES ENVIRONMENT_MODIFICATION
      "LSAN_OPTIONS=set:suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
endif()

# Warnings on for every target of ours (designated initialisers may leave members to their
# defaults, so that warning is off).
function(decotune_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion
                                           -Wno-missing-field-initializers
                                           $<$<BOOL:${DECOTUNE_WERROR}>:-Werror>)
endfunction()

find_package(yaml-cpp CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
# Qt first, then QCustomPlot's Qt 6 build (find_package(QCustomPlot) is the Qt 5 one).
find_package(Qt6 REQUIRED COMPONENTS Widgets PrintSupport Test)
find_package(QCustomPlotQt6 CONFIG REQUIRED)

add_subdirectory(engine)
add_subdirectory(analysis)
add_subdirectory(tuning)
add_subdirectory(presets)
add_subdirectory(app)

if(DECOTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DECOTUNE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DECOTUNE_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()
