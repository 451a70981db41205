# Micro-benchmarks (Google Benchmark, Debian libbenchmark-dev). Not part of ctest.
find_package(benchmark REQUIRED)

add_executable(complete_bench complete_bench.cpp)
target_link_libraries(complete_bench PRIVATE glovebake::posing benchmark::benchmark)
glovebake_defaults(complete_bench)

# bench/bake_bench.sh: accuracy of reduced / repacked files against the plain bake.
add_executable(gltf_motion_error gltf_motion_error.cpp)
target_link_libraries(gltf_motion_error PRIVATE glovebake::importers)
glovebake_defaults(gltf_motion_error)
