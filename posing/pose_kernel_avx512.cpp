// pose_kernel.inc compiled for x86-64-v4 (AVX-512): see posing/CMakeLists.txt.
#define GLOVEBAKE_KERNEL_BYTES 64
#include "posing/pose_kernel.inc"

namespace glovebake::pose_kernel {

void pose_block_avx512(const Plan& plan, const double* const* columns, BlockMotion* world,
                       const Output& output) {
  pose_block_impl(plan, columns, world, output);
}

void sincos_avx512(const double* x, double* sin, double* cos, std::size_t n) {
  sincos_impl(x, sin, cos, n);
}

}  // namespace glovebake::pose_kernel
