# Benchmarks across processes (Google Benchmark; not run by ctest).
add_executable(bench_lockstep bench_lockstep.cpp)
target_link_libraries(bench_lockstep PRIVATE foresight_core benchmark::benchmark foresight_warnings)
target_compile_definitions(bench_lockstep PRIVATE FORESIGHT_BIN="$<TARGET_FILE:foresight>")
add_dependencies(bench_lockstep foresight)
