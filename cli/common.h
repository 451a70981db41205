#pragma once
// Pieces several commands share: the --method option, calibrate's defaults, output extensions,
// refusing to overwrite a data set, and how to open a result in Blender.

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>

#include "bake/build_rig.h"
#include "cli/args.h"
#include "core/errors.h"
#include "posing/calibrate.h"

namespace glovebake::cli {

/// "2", "2s", "1.5 s", "500ms" as seconds > 0 (and at most 1e7 s); UsageError naming `option`
/// otherwise: what --duration and --hold take.
double parse_seconds(const std::string& option, const std::string& text);

/// --method value, or `fallback` when absent; UsageError for an unknown name.
CompletionMethod parse_method_option(const std::optional<std::string>& text,
                                     CompletionMethod fallback);

/// What `calibrate` does without options, and so what `demo` shows: method auto, negative
/// examples found and left out (docs/fidelity.md: with auto this halves the paper's mean and
/// max error on the sample; without rejection the max is not halved).
CalibrateOptions default_calibrate_options();

/// UsageError unless `out` ends in one of `extensions` (lower case with the dot, compared
/// case-insensitively): an output format the command does not write is a usage error (exit 2).
/// A whole-number option's value in lo..hi, or `fallback` when it was not given; UsageError
/// "OPTION: a whole number of WHAT from LO to HI" otherwise.
int whole_number_option(const std::optional<double>& value, const std::string& option,
                        const std::string& what, int lo, int hi, int fallback);

void require_extension(const std::string& out, std::initializer_list<const char*> extensions);

/// Each problem on its own line of stderr, as main prints an error: what rig, examples and
/// segment show before refusing to write anything.
void print_problems(std::span<const InputError> problems);

/// `v` with `digits` digits after the point ("3.14").
std::string fixed(double v, int digits);

/// --template right|left (rig, segment); right when absent, UsageError otherwise.
HandSide template_side_option(const std::optional<std::string>& text);

/// OutputError (exit 4) naming the first of `files` (relative to `dir`) that exists, unless
/// `overwrite`: `sample` and `demo` never replace a data set silently.
void refuse_existing(const std::filesystem::path& dir, std::initializer_list<const char*> files,
                     bool overwrite);

/// The shell command that opens `glb` in Blender through the import script at `script`
/// (exporter/blender_import.py: the take's rate and frame range, Debian 12's Smooth shading
/// workaround; --clear empties the startup scene) and, when the program was built beside it,
/// the Draco decoder library (BLENDER_EXTERN_DRACO_LIBRARY_PATH).
std::string blender_command(const std::filesystem::path& script, const std::filesystem::path& glb);

}  // namespace glovebake::cli
