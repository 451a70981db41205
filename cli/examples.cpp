// glovebake examples: a posture session folder to the examples manifest (bake/collect_examples.h).

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "bake/collect_examples.h"
#include "cli/bake_options.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "core/atomic_file.h"
#include "core/errors.h"

namespace glovebake::cli {
namespace {

int run_examples(Args& args) {
  auto out = args.option("--output", "-o");
  ExamplesRequest request;
  if (auto hold = args.option("--hold")) request.hold_s = parse_seconds("--hold", *hold);
  if (auto motion = args.number("--max-motion-mm")) {
    if (!(*motion > 0)) throw UsageError("--max-motion-mm expects millimetres > 0");
    request.max_motion_mm = *motion;
  }
  if (auto hand = args.option("--hand")) request.hand = *hand;
  const TakeReading reading = read_take_reading(args);
  request.columns = reading.columns.source;
  if (reading.time_unit) {
    request.time_unit = *reading.time_unit;
    request.time_unit_given = true;
  }
  auto rest = args.positionals();
  args.finish();
  if (rest.size() != 1) throw UsageError("expected one SESSION_DIR");
  if (!out) throw UsageError("missing -o EXAMPLES.json");
  require_extension(*out, {".json"});
  request.session_dir = rest[0];
  request.output = *out;
  std::vector<std::filesystem::path> inputs;
  if (!request.hand.empty()) inputs.push_back(request.hand);
  check_output(*out, inputs);

  const ExamplesResult result = collect_examples(request);
  std::cout << "steadiest " << fixed(request.hold_s, 2)
            << " s of each grasp (glove: largest sensor range in the window, raw units; "
               "markers: largest motion, mm)\n";
  for (const GraspWindows& g : result.grasps) {
    std::cout << "  " << std::left << std::setw(22) << g.name << std::right << " glove "
              << fixed(g.glove_window.t0_s, 3) << ".." << fixed(g.glove_window.t1_s, 3)
              << " s (rows " << g.glove_window.first + 1 << ".." << g.glove_window.last + 1
              << " of " << g.glove_rows << "), range " << fixed(g.glove_window.max_range, 1) << " ("
              << g.range_sensor << ");  markers frames " << g.first_frame << ".." << g.last_frame
              << " of " << g.marker_rows << ", motion " << fixed(g.motion.mm, 2) << " mm ("
              << g.motion_marker << ", frame " << g.motion_frame << ")\n";
  }
  if (!result.problems.empty()) {
    print_problems(result.problems);  // then what came of it (exit 3)
    throw InputError(*out, "",
                     "not written: " + std::to_string(result.problems.size()) + " of " +
                         std::to_string(result.grasps.size() + result.problems.size()) +
                         " grasps have problems (above)");
  }
  write_examples(*out, result.manifest);
  std::cout << "wrote " << *out << ": " << result.grasps.size() << " examples"
            << (request.hand.empty()
                    ? ", hand hand.json beside it (not checked: give --hand to check the "
                      "sensors and marker labels against the rig)"
                    : "")
            << "\n";
  return 0;
}

}  // namespace

const Command kExamplesCommand = {
    "examples", "pair a posture session's glove holds and marker captures: examples.json",
    "usage: glovebake examples SESSION_DIR -o EXAMPLES.json [--hand HAND.json] [--hold S]\n"
    "                          [--max-motion-mm X] [--columns FILE.json] [--time-unit s|ms|us]\n\n"
    "Pairs each grasp's glove hold <grasp>.glove.csv with its marker capture\n"
    "<grasp>.trc, .c3d or .csv in SESSION_DIR, picks the steadiest window of each (the glove:\n"
    "the window with the least total sensor variation; the markers: the run of frames of the\n"
    "same length, every marker present, with the least spread) and writes the posture\n"
    "examples manifest (glovebake-examples/1, docs/formats.md) with glove_window and\n"
    "marker_frames. A grasp without its partner, a file shorter than the window, a marker\n"
    "missing throughout and a hold that moved are errors, each named; nothing is written then.\n"
    "Marker motion is the largest distance of a marker's 0.1 s running mean from its mean\n"
    "over the window (the optical system's jitter is not motion).\n\n"
    "options:\n"
    "  -o, --output FILE  the manifest to write (.json); its paths are relative to its folder\n"
    "  --hand FILE    the rig (hand.json): its sensors must be in every hold and its marker\n"
    "                 labels in every capture, and only they count; without it every column\n"
    "                 and label counts and the manifest names hand.json beside it\n"
    "  --hold S       the window's length in both sessions (default 1 s; 2s, 1.5, 500ms)\n"
    "  --max-motion-mm X  the most a marker may move within the window (default 3 mm: a\n"
    "                 still hand sways 1-2 mm at the fingertips)\n"
    "  --columns FILE.json  the glove's column names → the rig's sensors (glovebake-columns/1),\n"
    "                 written into the manifest for calibrate\n"
    "  --time-unit U  the holds' time column: s (default), ms or us; never guessed for holds\n\n"
    "example: glovebake examples session/ -o examples.json --hand hand.json\n",
    run_examples};

}  // namespace glovebake::cli
