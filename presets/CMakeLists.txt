# decotune::presets: the shipped preset and scenario files and the code that reads, validates
# and writes them. The YAML files are compiled in, so the binaries find them by name anywhere.
set(BUILTIN_FILES)
file(GLOB PRESET_YAML CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.yaml)
file(GLOB SCENARIO_YAML CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.yaml)

set(BUILTIN_CPP ${CMAKE_CURRENT_BINARY_DIR}/builtin_files.cpp)
set(BUILTIN_BODY "")
foreach(kind IN ITEMS preset scenario)
  if(kind STREQUAL "preset")
    set(files ${PRESET_YAML})
  else()
    set(files ${SCENARIO_YAML})
  endif()
  foreach(f IN LISTS files)
    get_filename_component(stem ${f} NAME_WE)
    file(READ ${f} content)
    string(APPEND BUILTIN_BODY
           "    {\"${kind}\", \"${stem}\", R\"decotune_yaml(${content})decotune_yaml\"},\n")
  endforeach()
endforeach()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/builtin_files.cpp.in ${BUILTIN_CPP} @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PRESET_YAML} ${SCENARIO_YAML})

file(GLOB PRESETS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(decotune_presets ${PRESETS_SOURCES} ${BUILTIN_CPP})
add_library(decotune::presets ALIAS decotune_presets)
target_include_directories(decotune_presets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(decotune_presets PUBLIC decotune::engine decotune::tuning PRIVATE yaml-cpp)
target_compile_features(decotune_presets PUBLIC cxx_std_20)
decotune_warnings(decotune_presets)
