// pose_kernel.inc compiled for x86-64-v3 (AVX2, FMA): see posing/CMakeLists.txt.
#define GLOVEBAKE_KERNEL_BYTES 32
#include "posing/pose_kernel.inc"

namespace glovebake::pose_kernel {

void pose_block_avx2(const Plan& plan, const double* const* columns, BlockMotion* world,
                     const Output& output) {
  pose_block_impl(plan, columns, world, output);
}

void sincos_avx2(const double* x, double* sin, double* cos, std::size_t n) {
  sincos_impl(x, sin, cos, n);
}

}  // namespace glovebake::pose_kernel
