#pragma once
// The body of the four read_mesh targets (fuzz_read_mesh_<format>.cpp): any input must give a
// mesh whose attributes fit its vertices and whose triangles index them, or throw InputError.
// The input is mesh.<ext> in a scratch folder holding tests/fuzz/fixtures/mesh (the material
// library and texture the OBJ seeds name).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/errors.h"
#include "importers/read_mesh.h"
#include "tests/fuzz/fuzz_support.h"

namespace glovebake::fuzz {

inline void check_mesh(const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertex_count();
  GLOVEBAKE_FUZZ_CHECK(n > 0 && !mesh.triangles.empty());
  GLOVEBAKE_FUZZ_CHECK(mesh.normals.empty() || mesh.normals.size() == n);
  GLOVEBAKE_FUZZ_CHECK(mesh.uvs.empty() || mesh.uvs.size() == n);
  GLOVEBAKE_FUZZ_CHECK(mesh.colors.empty() || mesh.colors.size() == n);
  for (const auto& p : mesh.positions_mm) GLOVEBAKE_FUZZ_CHECK(p.allFinite());
  for (const auto& v : mesh.normals) GLOVEBAKE_FUZZ_CHECK(std::abs(v.norm() - 1.0f) < 1e-4f);
  for (const auto& t : mesh.uvs) GLOVEBAKE_FUZZ_CHECK(t.allFinite());
  for (const auto& c : mesh.colors)
    GLOVEBAKE_FUZZ_CHECK((c.array() >= 0.0f).all() && (c.array() <= 1.0f).all());
  for (const auto& t : mesh.triangles) {
    for (std::uint32_t i : t) GLOVEBAKE_FUZZ_CHECK(i < n);
  }
}

inline int fuzz_read_mesh(const char* target, const char* extension, const std::uint8_t* data,
                          std::size_t size) {
  static const Scratch scratch(target, "mesh");
  const auto path = scratch.write(std::string("mesh.") + extension, data, size);
  try {
    check_mesh(read_mesh(path, 1.0));
  } catch (const InputError& error) {
    refused(error);
  }
  return 0;
}

}  // namespace glovebake::fuzz
