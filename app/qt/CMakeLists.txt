# The QCustomPlot renderer of the workbench's figures (figure_view.hpp): the window's plot panels
# and `decotune plot` both draw with it. Qt stays out of its public header.
#
# src/cmd_plot.cpp, the `decotune plot` command, is compiled into decotune_cli
# (app/CMakeLists.txt) beside the other commands, so that it shares their flag checks without a
# link cycle between the two libraries.
add_library(decotune_qt STATIC src/figure_view.cpp)
add_library(decotune::qt ALIAS decotune_qt)
target_include_directories(decotune_qt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(decotune_qt PUBLIC cxx_std_20)
target_link_libraries(decotune_qt PUBLIC decotune::workbench
                                  PRIVATE decotune::presets Qt6::Widgets Qt6::PrintSupport
                                          QCustomPlotQt6::QCustomPlotQt6)
decotune_warnings(decotune_qt)
