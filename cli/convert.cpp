#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "cli/common.h"
#include "core/atomic_file.h"
#include "exporter/write_markers.h"
#include "importers/read_markers.h"

namespace glovebake::cli {
namespace {

int convert(Args& args) {
  auto out = args.option("--output", "-o");
  auto inputs = args.positionals();
  args.finish();
  if (inputs.size() != 1) throw UsageError("expected one input file");
  if (!out) throw UsageError("missing -o OUT.trc|OUT.csv");
  const std::filesystem::path in_path = inputs[0], out_path = *out;
  require_extension(*out, {".trc", ".csv"});
  check_output(out_path, std::span(&in_path, 1));

  const MarkerData data = read_markers(in_path);
  for (const std::string& w : data.warnings) std::cerr << "glovebake: warning: " << w << "\n";
  write_markers(out_path, data);
  std::size_t missing = 0;
  for (const auto& p : data.positions_mm) missing += is_missing(p);
  std::cout << "wrote " << out_path.string() << ": " << data.frame_count() << " frames, "
            << data.marker_count() << " markers, " << missing << " missing samples, millimetres";
  if (data.source_units != "mm") std::cout << " (converted from " << data.source_units << ")";
  std::cout << "\n";
  return 0;
}

}  // namespace

const Command kConvertCommand = {
    "convert", "convert marker files (C3D, TRC, CSV) to TRC or CSV",
    "usage: glovebake convert MARKERS.(c3d|trc|csv) -o OUT.(trc|csv)\n\n"
    "Writes every frame with labels kept; missing markers stay missing (empty cells).\n"
    "Output is in millimetres whatever the input unit; the unit conversion is reported.\n\n"
    "options:\n"
    "  -o, --output FILE  the .trc or .csv to write\n\n"
    "example: glovebake convert tests/data/c3d/Eb015pi.c3d -o Eb015pi.trc\n",
    convert};

}  // namespace glovebake::cli
