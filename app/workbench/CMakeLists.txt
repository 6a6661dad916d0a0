# What the workbench window and `decotune plot` show, computed without Qt.
add_library(decotune_workbench STATIC src/workbench.cpp)
add_library(decotune::workbench ALIAS decotune_workbench)
target_include_directories(decotune_workbench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(decotune_workbench PUBLIC decotune::engine decotune::analysis)
decotune_warnings(decotune_workbench)
