#pragma once
// Glove takes and static holds: CSV `time,<sensor>,...`, and the column maps that rename a
// glove's own channel names to the rig's sensors.

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/glove_take.h"

namespace glovebake {

/// A glove's own column names → the rig's sensor names (or "time"): `--columns FILE.json`,
/// {"format": "glovebake-columns/1", "columns": {"their_name": "rig_sensor", ...}}.
struct ColumnMap {
  std::string source;                                        // the map's file, for messages
  std::vector<std::pair<std::string, std::string>> columns;  // theirs → ours, in file order
};

/// Reads a column map. InputError (file, JSON pointer) for anything but the format above: a
/// name mapped twice, two names mapped to one, empty names, unknown keys.
ColumnMap read_column_map(const std::filesystem::path& path);

/// The unit of a take's time column; times_s are always seconds.
enum class TimeUnit { s, ms, us };
const char* time_unit_name(TimeUnit unit);  // "s", "ms", "us"
double seconds_per(TimeUnit unit);          // 1, 1e-3, 1e-6

struct GloveCsvOptions {
  ColumnMap columns;  // applied to the header before anything else looks at its names
  /// Absent: seconds, and a take whose times look like ms or us read as seconds
  /// (looks_like_time_unit) is refused, suggesting --time-unit. Given: that unit, no question.
  std::optional<TimeUnit> time_unit = TimeUnit::s;
  unsigned threads = 1;  // a long file is parsed on up to this many threads (same take)
};

/// What read_glove_csv found out about the file's form (inspect reports it).
struct GloveCsvForm {
  bool bom = false;             // a UTF-8 byte order mark (skipped)
  char separator = ',';         // ',', ';' or '\t': the one the header line uses
  bool quoted = false;          // some header cell was in double quotes
  bool decimal_comma = false;   // some value used ',' as its decimal mark (';' and tab files only)
  std::size_t header_line = 0;  // 1-based
  std::string time_column;      // the time column's name as written
  TimeUnit time_unit = TimeUnit::s;
  std::vector<std::pair<std::string, std::string>> renamed;  // columns the map renamed
};

/// "comma", "semicolon", "tab".
const char* separator_name(char separator);

/// Reads every column. The header is the first line that is not blank or a '#' comment; a
/// UTF-8 byte order mark before it is skipped; its separator (',', ';' or tab) is the one it
/// uses most outside double quotes, and every line uses it. Header cells may be quoted ("",
/// an escaped quote, inside); the time column is the one named `time` in any case. Data cells
/// are numbers, optionally in double quotes; in ';' and tab separated files a ',' in a number
/// is its decimal mark (a ',' file cannot have one). An empty cell (or "nan") is a dropout,
/// stored as NaN. Time must never decrease. Throws InputError naming line and column (the
/// first error in the file). `form` (may be null) gets what was detected.
GloveTake read_glove_csv(const std::filesystem::path& path, const GloveCsvOptions& options,
                         GloveCsvForm* form = nullptr);
/// Seconds, no column map.
GloveTake read_glove_csv(const std::filesystem::path& path, unsigned threads = 1);

/// When time stamps read as seconds look like another unit: the median positive step is at
/// least 1 s (a glove below 1 Hz), and read as ms (steps 1..100: 10..1000 Hz) or us (steps
/// 500..100000) it is a glove's rate. nullopt: seconds are plausible.
std::optional<TimeUnit> looks_like_time_unit(std::span<const double> times_s);

/// Reorders/selects the columns of `take` to exactly `sensors` (moving them when they are
/// already those); a missing sensor is an InputError naming `source` (the take's file).
GloveTake select_sensors(GloveTake take, std::span<const std::string> sensors,
                         const std::string& source);

/// A static hold reduced to one value per sensor: the median over [t0, t1] (whole take if no
/// window), ignoring dropouts. A sensor with no sample in the window is an InputError.
std::vector<double> hold_vector(const GloveTake& take,
                                std::optional<std::pair<double, double>> window,
                                const std::string& source);

}  // namespace glovebake
