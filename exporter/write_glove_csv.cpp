#include "exporter/write_glove_csv.h"

#include <cmath>

#include "core/atomic_file.h"
#include "importers/text_cells.h"

namespace glovebake {

void write_glove_csv(const std::filesystem::path& path, const GloveTake& take) {
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "time";
  for (const auto& sensor : take.sensors) out << ',' << sensor;
  out << '\n';
  std::string row;
  for (std::size_t f = 0; f < take.frame_count(); ++f) {
    row = text::format_exact(take.times_s[f]);
    for (std::size_t s = 0; s < take.sensor_count(); ++s) {
      row += ',';
      const double v = take.at(f, s);
      if (!std::isnan(v)) row += text::format_exact(v);
    }
    row += '\n';
    out << row;
  }
  file.commit();
}

}  // namespace glovebake
