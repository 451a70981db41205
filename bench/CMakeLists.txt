# Micro-benchmarks (Google Benchmark, Debian libbenchmark-dev). Not part of ctest.
find_package(benchmark REQUIRED)

add_executable(complete_bench complete_bench.cpp)
target_link_libraries(complete_bench PRIVATE glovebake::posing benchmark::benchmark)
glovebake_defaults(complete_bench)

# bench/bake_bench.sh: accuracy of reduced / repacked files against the plain bake.
add_executable(gltf_motion_error gltf_motion_error.cpp)
target_link_libraries(gltf_motion_error PRIVATE glovebake::importers)
glovebake_defaults(gltf_motion_error)

# capture --live: arrival -> written latency of the live preview at a glove's rate.
add_executable(live_latency live_latency.cpp)
target_link_libraries(live_latency PRIVATE glovebake::bake glovebake::capture glovebake::samples)
target_compile_definitions(live_latency PRIVATE
  GLOVEBAKE_PROFILES_DIR="${PROJECT_SOURCE_DIR}/profiles")
glovebake_defaults(live_latency)
