# Benchmarks (not tests): each benchmarks/bench_<name>.cpp becomes the executable bench_<name>,
# built with -O3 -fno-math-errno. Run them by hand, e.g. ./build/benchmarks/bench_mechanization.
file(GLOB SINS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${SINS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sins::sins sins_warnings sins_fast Threads::Threads)
endforeach()
