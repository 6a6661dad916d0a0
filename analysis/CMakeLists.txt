# decotune::analysis: describing functions, quasi-linear models, rules. Depends on the engine.
file(GLOB ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(decotune_analysis ${ANALYSIS_SOURCES})
add_library(decotune::analysis ALIAS decotune_analysis)
target_include_directories(decotune_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(decotune_analysis PUBLIC decotune::engine)
target_compile_features(decotune_analysis PUBLIC cxx_std_20)
decotune_warnings(decotune_analysis)
