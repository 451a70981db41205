# Micro-benchmarks (Google Benchmark, Debian libbenchmark-dev). Not part of ctest.
find_package(benchmark REQUIRED)

add_executable(complete_bench complete_bench.cpp)
target_link_libraries(complete_bench PRIVATE glovebake::posing benchmark::benchmark)
glovebake_defaults(complete_bench)
