# decotune::tuning: the tuning problem and optimiser wrapper. Depends on analysis and engine.
# Header-only until the tuning work lands; NLopt is linked here once it is used.
add_library(decotune_tuning INTERFACE)
add_library(decotune::tuning ALIAS decotune_tuning)
target_include_directories(decotune_tuning INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(decotune_tuning INTERFACE decotune::analysis decotune::engine)
target_compile_features(decotune_tuning INTERFACE cxx_std_20)
