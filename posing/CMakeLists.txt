# Registration, example transforms, completion, posing, calibration. Plain data in and out: no
# file I/O, only core and Eigen.
add_library(glovebake_posing STATIC
  calibrate.cpp
  complete.cpp
  coverage.cpp
  example_transforms.cpp
  pose.cpp
  pose_kernel_generic.cpp
  joint_centres.cpp
  register_points.cpp
  track_root.cpp
  # beyond the paper: kinematic / coupled / automatic completion, negative-example detection
  detect_negatives.cpp
  fit_coupled.cpp
  fit_kinematic.cpp
  select_completion.cpp
)
add_library(glovebake::posing ALIAS glovebake_posing)
find_package(Threads REQUIRED)
target_link_libraries(glovebake_posing PUBLIC glovebake::core Eigen3::Eigen PRIVATE Threads::Threads)
glovebake_defaults(glovebake_posing)
# The per-frame loops of pose_take run over blocks of frames and are meant to vectorise:
# sqrt without errno (never read) and GCC's -O3 cost model instead of -O2's "very cheap" one.
target_compile_options(glovebake_posing PRIVATE -fno-math-errno
                       $<$<CXX_COMPILER_ID:GNU>:-fvect-cost-model=dynamic>)

# pose_kernel.inc once more per x86-64 vector level, picked at run time by the CPU (pose.cpp), so
# a build for the baseline target still poses at the machine's width. The dispatch asks for the
# x86-64-v3/v4 levels by name, which clang-14 (the fuzz build) does not know: generic there.
include(CheckCXXSourceCompiles)
check_cxx_source_compiles("int main() { return __builtin_cpu_supports(\"x86-64-v4\"); }"
                          GLOVEBAKE_CPU_SUPPORTS_LEVELS)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND GLOVEBAKE_CPU_SUPPORTS_LEVELS)
  target_sources(glovebake_posing PRIVATE pose_kernel_avx2.cpp pose_kernel_avx512.cpp)
  set_source_files_properties(pose_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v3")
  set_source_files_properties(pose_kernel_avx512.cpp PROPERTIES
                              COMPILE_OPTIONS "-march=x86-64-v4;-mprefer-vector-width=512")
  target_compile_definitions(glovebake_posing PRIVATE GLOVEBAKE_X86_POSE_KERNELS=1)
endif()
