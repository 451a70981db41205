// libFuzzer target for read_mesh on STL files (body: fuzz_read_mesh.h).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_read_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return glovebake::fuzz::fuzz_read_mesh("read_mesh_stl", "stl", data, size);
}
