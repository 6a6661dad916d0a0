find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(decotune_tests ${TEST_SOURCES})
target_link_libraries(decotune_tests PRIVATE decotune_cli decotune::workbench decotune::presets decotune::engine
                                             decotune::analysis decotune::tuning
                                             GTest::gtest_main)
# cli_plot_test.cpp draws with the renderer on QCustomPlot widgets.
target_link_libraries(decotune_tests PRIVATE decotune::qt Qt6::Widgets
                                             QCustomPlotQt6::QCustomPlotQt6)
target_compile_definitions(decotune_tests PRIVATE
  DECOTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DECOTUNE_CLI="$<TARGET_FILE:decotune>")
add_dependencies(decotune_tests decotune)
decotune_warnings(decotune_tests)
gtest_discover_tests(decotune_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 ${DECOTUNE_SANITIZER_TEST_PROPERTIES})

# The window (Qt Test, offscreen).
add_subdirectory(gui)
