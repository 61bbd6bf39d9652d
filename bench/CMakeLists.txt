# Google Benchmark programs (KEYRIG_BUILD_BENCH; ON in the ci preset so that CI keeps them
# compiling). Run by hand (bench/run.sh prints the side-by-side table); results go in
# docs/perf.md. ctest runs only a one-iteration smoke pass (bench_smoke), never for timing.
find_package(benchmark REQUIRED)
file(GLOB KEYRIG_BENCH_SOURCES CONFIGURE_DEPENDS bench_*.cpp)
add_executable(keyrig_bench ${KEYRIG_BENCH_SOURCES} fixtures.cpp)
target_link_libraries(keyrig_bench PRIVATE keyrig_pipeline keyrig_demo keyrig_io keyrig_core
  benchmark::benchmark benchmark::benchmark_main keyrig_warnings)
if(KEYRIG_BUILD_TESTS)
  # Smoke only: every benchmark once, on the smallest sizes that still build the fixtures.
  add_test(NAME bench_smoke COMMAND keyrig_bench --benchmark_min_time=0
           --benchmark_filter=^BM_Solve|^BM_SkinMesh/vertices:16384|^BM_Parse)
endif()
