# Google Benchmark programs. Results and the commands that made them: docs/performance.md.
find_package(benchmark CONFIG REQUIRED)

add_executable(decotune_bench_engine engine_bench.cpp)
target_link_libraries(decotune_bench_engine PRIVATE decotune::engine benchmark::benchmark)
decotune_warnings(decotune_bench_engine)

add_executable(decotune_step_profile step_profile.cpp)
target_link_libraries(decotune_step_profile PRIVATE decotune::engine)
decotune_warnings(decotune_step_profile)

add_executable(decotune_bench_analysis analysis_bench.cpp)
target_link_libraries(decotune_bench_analysis PRIVATE decotune::analysis decotune::presets
                                                      benchmark::benchmark)
decotune_warnings(decotune_bench_analysis)

add_executable(decotune_bench_flight flight_bench.cpp)
target_link_libraries(decotune_bench_flight PRIVATE decotune::engine decotune::presets
                                                    benchmark::benchmark)
decotune_warnings(decotune_bench_flight)

add_executable(decotune_bench_tuning tuning_bench.cpp)
target_link_libraries(decotune_bench_tuning PRIVATE decotune::tuning decotune::presets benchmark::benchmark)
decotune_warnings(decotune_bench_tuning)

add_executable(decotune_bench_gui_redraw gui_redraw_bench.cpp)
target_link_libraries(decotune_bench_gui_redraw PRIVATE decotune::workbench decotune::qt
                                                        decotune::presets Qt6::Widgets
                                                        QCustomPlotQt6::QCustomPlotQt6
                                                        benchmark::benchmark)
decotune_warnings(decotune_bench_gui_redraw)
