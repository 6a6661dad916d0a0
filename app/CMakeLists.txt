# The `decotune` command-line program: thin, it calls the libraries and formats results.
add_library(decotune_cli STATIC src/cli.cpp src/cmd_simulate.cpp src/cmd_analysis.cpp
                               src/csv_trace.cpp src/json_output.cpp src/svg_plot.cpp
                               src/cmd_tune.cpp src/tune_job.cpp src/cmd_batch.cpp)
target_include_directories(decotune_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(decotune_cli PUBLIC decotune::engine decotune::analysis decotune::tuning
                                          decotune::presets
                                   PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(decotune_cli PRIVATE DECOTUNE_VERSION="${PROJECT_VERSION}")
decotune_warnings(decotune_cli)

add_executable(decotune src/main.cpp)
target_link_libraries(decotune PRIVATE decotune_cli)
decotune_warnings(decotune)
