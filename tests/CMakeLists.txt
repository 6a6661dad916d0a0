find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(decotune_tests ${TEST_SOURCES})
target_link_libraries(decotune_tests PRIVATE decotune_cli decotune::workbench decotune::presets decotune::engine
                                             decotune::analysis decotune::tuning
                                             GTest::gtest_main)
# cli_plot_test.cpp draws with the renderer on QCustomPlot widgets.
target_link_libraries(decotune_tests PRIVATE yaml-cpp)
target_link_libraries(decotune_tests PRIVATE decotune::qt Qt6::Widgets
                                             QCustomPlotQt6::QCustomPlotQt6)
target_compile_definitions(decotune_tests PRIVATE
  DECOTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DECOTUNE_CLI="$<TARGET_FILE:decotune>")
add_dependencies(decotune_tests decotune)
decotune_warnings(decotune_tests)
# The reference C implementation under firmware/ built in twice, with powf and with DECO_FAST_POW
# (fast_pow_firmware.c, for fast_pow_test.cpp): C99 with the warnings the firmware is held to.
foreach(variant libm fast)
  add_library(decotune_test_firmware_${variant} OBJECT fast_pow_firmware.c)
  set_target_properties(decotune_test_firmware_${variant} PROPERTIES
                        C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_compile_options(decotune_test_firmware_${variant} PRIVATE
                         -Wall -Wextra -Wpedantic -Wdouble-promotion
                         $<$<BOOL:${DECOTUNE_WERROR}>:-Werror>)
  target_link_libraries(decotune_tests PRIVATE decotune_test_firmware_${variant})
endforeach()
target_compile_definitions(decotune_test_firmware_fast PRIVATE DECO_TEST_FAST_POW=1)
gtest_discover_tests(decotune_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-BadInput*"
                     PROPERTIES TIMEOUT 300 ${DECOTUNE_SANITIZER_TEST_PROPERTIES})
# The bad-input table (tests/bad_input_test.cpp, some 590 cases, each a run of the real binary)
# as four CTest tests by GoogleTest's own sharding: one process per case would cost more than
# the cases themselves in the sanitized build. A failing case is named in the test's output.
foreach(shard RANGE 3)
  add_test(NAME BadInput.shard${shard} COMMAND decotune_tests --gtest_filter=BadInput*)
  set_tests_properties(BadInput.shard${shard} PROPERTIES
                       ENVIRONMENT "GTEST_TOTAL_SHARDS=4;GTEST_SHARD_INDEX=${shard}"
                       TIMEOUT 600 ${DECOTUNE_SANITIZER_TEST_PROPERTIES})
endforeach()

# The window (Qt Test, offscreen).
add_subdirectory(gui)
