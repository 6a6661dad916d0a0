# decotune::tuning: the tuning problem and optimiser wrapper. Depends on analysis and engine.
# NLopt is private: no NLopt type appears in a public header.
find_package(NLopt CONFIG REQUIRED HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
file(GLOB TUNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(decotune_tuning ${TUNING_SOURCES})
add_library(decotune::tuning ALIAS decotune_tuning)
target_include_directories(decotune_tuning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(decotune_tuning PUBLIC decotune::analysis decotune::engine
                                      PRIVATE NLopt::nlopt_cxx)
target_compile_features(decotune_tuning PUBLIC cxx_std_20)
decotune_warnings(decotune_tuning)
