# The window's tests: every tests/gui/*_test.cpp is its own Qt Test program (QTEST_MAIN), linked
# to the window's library and run by CTest on the offscreen platform.
set(CMAKE_AUTOMOC ON)

file(GLOB GUI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${GUI_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(gui_${name} ${source})
  target_link_libraries(gui_${name} PRIVATE decotune_gui_lib Qt6::Test)
  target_compile_definitions(gui_${name} PRIVATE
    DECOTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DECOTUNE_GUI="$<TARGET_FILE:decotune-gui>")
  add_dependencies(gui_${name} decotune-gui)
  decotune_warnings(gui_${name})
  add_test(NAME gui.${name} COMMAND gui_${name})
  set_tests_properties(gui.${name} PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen"
                                              TIMEOUT 600 ${DECOTUNE_SANITIZER_TEST_PROPERTIES})
endforeach()
