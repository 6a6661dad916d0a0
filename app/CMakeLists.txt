# The `decotune` command-line program and the `decotune-gui` window: thin, they call the
# libraries and format results.

add_subdirectory(workbench)  # the figures as data, no Qt
add_subdirectory(qt)         # their QCustomPlot renderer (and `decotune plot`'s drawing)
add_subdirectory(gui)        # the decotune-gui window

# The reference C implementation under firmware/, compiled in so `export` writes it beside the
# parameter header.
set(FIRMWARE_H_FILE ${PROJECT_SOURCE_DIR}/firmware/decotune_estimators.h)
set(FIRMWARE_C_FILE ${PROJECT_SOURCE_DIR}/firmware/decotune_estimators.c)
file(READ ${FIRMWARE_H_FILE} FIRMWARE_H)
file(READ ${FIRMWARE_C_FILE} FIRMWARE_C)
set(FIRMWARE_CPP ${CMAKE_CURRENT_BINARY_DIR}/firmware_files.cpp)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/firmware_files.cpp.in ${FIRMWARE_CPP} @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FIRMWARE_H_FILE}
                                                                ${FIRMWARE_C_FILE})

add_library(decotune_cli STATIC src/cli.cpp src/cmd_simulate.cpp src/cmd_analysis.cpp
                               src/csv_trace.cpp src/json_output.cpp src/svg_plot.cpp
                               src/cmd_tune.cpp src/tune_job.cpp src/cmd_batch.cpp
                               src/cmd_export.cpp src/export.cpp src/export_flight_stacks.cpp
                               qt/src/cmd_plot.cpp
                               ${FIRMWARE_CPP})
target_include_directories(decotune_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# `plot` draws with the QCustomPlot renderer (decotune::qt) and starts a QApplication.
target_link_libraries(decotune_cli PUBLIC decotune::engine decotune::analysis decotune::tuning
                                          decotune::presets
                                   PRIVATE decotune::workbench decotune::qt Qt6::Widgets
                                           CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(decotune_cli PRIVATE DECOTUNE_VERSION="${PROJECT_VERSION}")
decotune_warnings(decotune_cli)

add_executable(decotune src/main.cpp)
target_link_libraries(decotune PRIVATE decotune_cli)
decotune_warnings(decotune)
