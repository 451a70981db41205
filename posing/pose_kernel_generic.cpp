// pose_kernel.inc compiled for the build's baseline target.
#define GLOVEBAKE_KERNEL_BYTES 16
#include "posing/pose_kernel.inc"

namespace glovebake::pose_kernel {

void pose_block_generic(const Plan& plan, const double* const* columns, BlockMotion* world,
                        const Output& output) {
  pose_block_impl(plan, columns, world, output);
}

void sincos_generic(const double* x, double* sin, double* cos, std::size_t n) {
  sincos_impl(x, sin, cos, n);
}

}  // namespace glovebake::pose_kernel
