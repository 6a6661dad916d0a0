# decotune::engine: models and simulation. No Qt, no file formats.
file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(decotune_engine ${ENGINE_SOURCES})
add_library(decotune::engine ALIAS decotune_engine)
target_include_directories(decotune_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(decotune_engine PUBLIC cxx_std_20)
decotune_warnings(decotune_engine)
