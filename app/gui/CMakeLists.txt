# The `decotune-gui` workbench window: Qt Widgets panels over the workbench library, the
# QCustomPlot renderer and the presets. Thin: every number it shows is computed by the libraries.
set(CMAKE_AUTOMOC ON)

# Every panel of the window (the tuning panel and the export dialog included) goes into one
# library, so the tests can drive the widgets without the program's main().
file(GLOB DECOTUNE_GUI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
list(REMOVE_ITEM DECOTUNE_GUI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)

add_library(decotune_gui_lib STATIC ${DECOTUNE_GUI_SOURCES})
target_include_directories(decotune_gui_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(decotune_gui_lib PUBLIC cxx_std_20)
target_link_libraries(decotune_gui_lib PUBLIC decotune::workbench decotune::qt decotune_cli
                                              decotune::tuning decotune::presets Qt6::Widgets
                                              QCustomPlotQt6::QCustomPlotQt6)
decotune_warnings(decotune_gui_lib)

add_executable(decotune-gui main.cpp)
target_link_libraries(decotune-gui PRIVATE decotune_gui_lib)
decotune_warnings(decotune-gui)
