cmake_minimum_required(VERSION 3.25)
project(glovebake VERSION 0.1.0 LANGUAGES C CXX)

option(GLOVEBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GLOVEBAKE_TESTS "Build the test suite" ON)
option(GLOVEBAKE_BENCH "Build the benchmarks" ON)
# libFuzzer targets (tests/fuzz, clang only): every library carries the fuzzer's coverage
# instrumentation and ASan + UBSan, so configure a build of its own (make fuzz: build/fuzz).
option(GLOVEBAKE_FUZZ "Build the libFuzzer targets (clang; instruments every library)" OFF)
if(GLOVEBAKE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GLOVEBAKE_FUZZ needs clang (CC=clang-14 CXX=clang++-14), found "
                      "${CMAKE_CXX_COMPILER_ID}")
endif()

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Every dependency is a Debian 12 package (scripts/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)

# Flags per target, never global: C++20, warnings, and the optional sanitizers.
function(glovebake_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(GLOVEBAKE_SANITIZE)
    target_compile_options(${target} PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer
                                            -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
  if(GLOVEBAKE_FUZZ)
    # Coverage for libFuzzer without its main(); the targets link -fsanitize=fuzzer.
    target_compile_options(${target} PUBLIC -fsanitize=fuzzer-no-link,address,undefined
                                            -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(posing)
add_subdirectory(importers)
add_subdirectory(animation)
add_subdirectory(exporter)
add_subdirectory(scan)
add_subdirectory(viewer)
add_subdirectory(plot)
add_subdirectory(render)
add_subdirectory(capture)
add_subdirectory(bake)
add_subdirectory(cli)
add_subdirectory(samples)
add_subdirectory(evaluation)
add_subdirectory(tools)

if(GLOVEBAKE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(GLOVEBAKE_BENCH)
  add_subdirectory(bench)
endif()
