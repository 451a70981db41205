#include "importers/read_glove_csv.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string_view>
#include <system_error>
#include <thread>

#include "core/errors.h"
#include "importers/json_reader.h"
#include "importers/text_cells.h"

namespace glovebake {
namespace {

// Files smaller than this are parsed on one thread (starting threads would cost more).
constexpr std::size_t kBytesPerThread = 1 << 20;

std::string line_place(std::size_t line, std::string_view column = {}) {
  std::string place = "line " + std::to_string(line);
  if (!column.empty()) place += ", column '" + std::string(column) + "'";
  return place;
}

std::string read_whole_file(const std::filesystem::path& path, const std::string& source) {
  // A directory opens, and seeking to its end gives a size of 2^63 - 1 (std::bad_alloc).
  std::error_code error;
  if (std::filesystem::exists(path, error) && !std::filesystem::is_regular_file(path, error))
    throw InputError(source, "", "not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "", "cannot open glove CSV");
  std::string bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(source, "", "cannot read glove CSV");
  bytes.resize(static_cast<std::size_t>(size));
  in.seekg(0);
  in.read(bytes.data(), size);
  if (in.gcount() != size) throw InputError(source, "", "cannot read glove CSV");
  return bytes;
}

// The line at `at` < end ('\n'-terminated, except perhaps the last), without a trailing '\r'
// (CRLF files), as text::read_line gives it; `at` moves to the next line.
std::string_view next_line(const char*& at, const char* end) {
  const char* stop =
      static_cast<const char*>(std::memchr(at, '\n', static_cast<std::size_t>(end - at)));
  std::string_view line(at, static_cast<std::size_t>((stop ? stop : end) - at));
  at = stop ? stop + 1 : end;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

template <typename Visit>
void for_each_line(const char* begin, const char* end, Visit&& visit) {
  while (begin < end) visit(next_line(begin, end));
}

// Blank lines and '#' comments are skipped anywhere.
bool skipped(std::string_view line) { return text::trim(line).empty() || line.front() == '#'; }

constexpr char kSeparators[] = {',', ';', '\t'};

// The separator the header uses most outside double quotes (',' on a tie or for one column).
char detect_separator(std::string_view line) {
  std::size_t counts[3] = {0, 0, 0};
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    for (int i = 0; i < 3; ++i) counts[i] += !quoted && c == kSeparators[i];
  }
  int best = 0;
  for (int i = 1; i < 3; ++i) best = counts[i] > counts[best] ? i : best;
  return kSeparators[best];
}

// Header cells split on `separator`, each trimmed and, when in double quotes, unquoted ("" is
// a quote inside). Throws for an unterminated quote or text after a closing one.
std::vector<std::string> header_cells(std::string_view line, char separator, bool& quoted,
                                      const std::string& source, const std::string& place) {
  std::vector<std::string> cells;
  std::size_t at = 0;
  for (;;) {
    while (at < line.size() && line[at] != separator && text::is_blank(line[at])) ++at;
    std::string cell;
    if (at < line.size() && line[at] == '"') {
      quoted = true;
      ++at;
      for (;;) {
        if (at >= line.size())
          throw InputError(source, place, "a header cell's quote is not closed");
        if (line[at] == '"') {
          if (at + 1 < line.size() && line[at + 1] == '"') {
            cell += '"';
            at += 2;
            continue;
          }
          ++at;
          break;
        }
        cell += line[at++];
      }
      while (at < line.size() && line[at] != separator && text::is_blank(line[at])) ++at;
      if (at < line.size() && line[at] != separator) {
        throw InputError(
            source, place,
            "text after the closing quote of header cell " + std::to_string(cells.size() + 1));
      }
    } else {
      const std::size_t stop = std::min(line.find(separator, at), line.size());
      cell = std::string(text::trim(line.substr(at, stop - at)));
      at = stop;
    }
    cells.push_back(std::move(cell));
    if (at >= line.size()) return cells;
    ++at;  // the separator
  }
}

std::string shown_separator(char separator) {
  return separator == '\t' ? "tab" : "'" + std::string(1, separator) + "'";
}

// One run of whole lines of the body, parsed on its own thread straight into the take's columns.
struct Chunk {
  const char* begin = nullptr;
  const char* end = nullptr;
  std::size_t lines = 0;        // all lines, for numbering
  std::size_t frames = 0;       // data lines
  std::size_t first_line = 0;   // number of its first line in the file
  std::size_t first_frame = 0;  // index of its first data line in the take
  std::size_t first_data_line = 0;
  bool first_time_read = false;  // the first data line's time parsed (times_s[first_frame])
  bool decimal_comma = false;    // a value had a decimal comma
  std::exception_ptr error;
  std::size_t error_line = 0;
};

class BodyParser {
 public:
  BodyParser(const std::string& source, const std::vector<std::string>& header,
             std::size_t time_column, char separator, GloveTake& take)
      : source_(source),
        header_(header),
        time_column_(time_column),
        separator_(separator),
        take_(take) {}

  void count(Chunk& chunk) const {
    for_each_line(chunk.begin, chunk.end, [&](std::string_view line) {
      if (chunk.frames == 0) chunk.first_data_line = chunk.lines;  // relative until numbered
      ++chunk.lines;
      chunk.frames += skipped(line) ? 0 : 1;
    });
  }

  // Throws the chunk's first error (InputError naming line and column).
  void parse(Chunk& chunk) const {
    const std::size_t frames = take_.frame_count();
    std::size_t line_number = chunk.first_line;
    std::size_t frame = chunk.first_frame;
    for_each_line(chunk.begin, chunk.end, [&](std::string_view line) {
      const std::size_t number = line_number++;
      if (skipped(line)) return;
      chunk.error_line = number;
      const std::size_t cells =
          1 + static_cast<std::size_t>(std::count(line.begin(), line.end(), separator_));
      if (cells != header_.size()) throw_cell_count(number, line, cells);
      std::size_t sensor = 0;
      std::size_t start = 0;
      for (std::size_t c = 0; c < cells; ++c) {
        std::size_t stop = line.find(separator_, start);
        if (stop == std::string_view::npos) stop = line.size();
        const std::string_view cell = text::trim(line.substr(start, stop - start));
        start = stop + 1;
        const bool is_time = c == time_column_;
        double value = std::numeric_limits<double>::quiet_NaN();
        std::string_view digits = cell;
        if (digits.size() >= 2 && digits.front() == '"' && digits.back() == '"')
          digits = text::trim(digits.substr(1, digits.size() - 2));
        // A ',' in a ';' or tab separated file can only be a decimal comma.
        char buffer[64];
        if (separator_ != ',' && digits.find(',') != std::string_view::npos &&
            digits.size() < sizeof buffer) {
          std::replace_copy(digits.begin(), digits.end(), buffer, ',', '.');
          digits = std::string_view(buffer, digits.size());
          chunk.decimal_comma = true;
        }
        if (!is_time && (digits.empty() || text::is_nan_text(digits))) {
          // dropout
        } else if (auto parsed = text::parse_finite(digits)) {
          value = *parsed;
        } else {
          throw InputError(source_, line_place(number, header_[c]),
                           text::number_problem(cell, is_time ? "time" : "value"));
        }
        if (is_time) {
          if (frame > chunk.first_frame && value < take_.times_s[frame - 1])
            throw_goes_back(number, value, take_.times_s[frame - 1]);
          take_.times_s[frame] = value;
          chunk.first_time_read = chunk.first_time_read || frame == chunk.first_frame;
        } else {
          take_.values[sensor++ * frames + frame] = value;
        }
      }
      ++frame;
    });
  }

  // The count is off; when the line has one cell and another separator, that is why.
  [[noreturn]] void throw_cell_count(std::size_t number, std::string_view line,
                                     std::size_t cells) const {
    std::string what =
        "expected " + std::to_string(header_.size()) + " cells, found " + std::to_string(cells);
    for (char other : kSeparators) {
      if (other != separator_ && cells == 1 && line.find(other) != std::string_view::npos) {
        what += " (the header is separated by " + shown_separator(separator_) + ", this line by " +
                shown_separator(other) + ")";
        break;
      }
    }
    throw InputError(source_, line_place(number), what);
  }

  [[noreturn]] void throw_goes_back(std::size_t line, double value, double previous) const {
    throw InputError(source_, line_place(line, "time"),
                     "time " + text::format_exact(value) + " s goes back (previous " +
                         text::format_exact(previous) + " s)");
  }

 private:
  const std::string& source_;
  const std::vector<std::string>& header_;
  std::size_t time_column_;
  char separator_;
  GloveTake& take_;
};

// Runs f(i) for i in [0, n), on up to n threads (the calling one included).
template <typename F>
void run_each(std::size_t n, F&& f) {
  std::vector<std::jthread> workers;
  for (std::size_t i = 1; i < n; ++i) workers.emplace_back([&f, i] { f(i); });
  if (n > 0) f(0);
}

}  // namespace

GloveTake read_glove_csv(const std::filesystem::path& path, unsigned threads) {
  GloveCsvOptions options;
  options.threads = threads;
  return read_glove_csv(path, options);
}

GloveTake read_glove_csv(const std::filesystem::path& path, const GloveCsvOptions& options,
                         GloveCsvForm* form_out) {
  const std::string source = path.string();
  const std::string bytes = read_whole_file(path, source);
  const char* const end = bytes.data() + bytes.size();
  GloveCsvForm form;

  const char* body = bytes.data();
  if (bytes.rfind("\xEF\xBB\xBF", 0) == 0) {
    form.bom = true;
    body += 3;
  } else if (bytes.rfind("\xFF\xFE", 0) == 0 || bytes.rfind("\xFE\xFF", 0) == 0) {
    throw InputError(source, "byte 0", "UTF-16 text (byte order mark); save the CSV as UTF-8");
  }
  // The header: the first line that is not blank or a comment.
  std::size_t line_number = 0;
  std::vector<std::string> written;  // the header's names as the file has them
  while (body < end && written.empty()) {
    const std::string_view line = next_line(body, end);
    ++line_number;
    if (skipped(line)) continue;
    if (line.find('\0') != std::string_view::npos) {
      throw InputError(source, line_place(line_number), "binary data, not a CSV text file");
    }
    form.separator = detect_separator(line);
    written = header_cells(line, form.separator, form.quoted, source, line_place(line_number));
  }
  if (written.empty())
    throw InputError(source, "line 1", "empty file: expected a header 'time,<sensor>,...'");
  form.header_line = line_number;

  // The column map renames first: every later check sees the rig's names.
  std::vector<std::string> header = written;
  for (std::string& name : header) {
    for (const auto& [theirs, ours] : options.columns.columns) {
      if (name == theirs) {
        form.renamed.emplace_back(theirs, ours);
        name = ours;
        break;
      }
    }
  }
  const std::string place = line_place(line_number);
  std::size_t time_column = header.size();
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c].empty())
      throw InputError(source, place, "column " + std::to_string(c + 1) + " has no name");
    const auto first = std::find(header.begin(), header.begin() + c, header[c]);
    if (first != header.begin() + c) {
      const std::size_t other = static_cast<std::size_t>(first - header.begin());
      std::string what = "column '" + header[c] + "' appears twice (columns " +
                         std::to_string(other + 1) + " and " + std::to_string(c + 1) + ")";
      if (written[c] != header[c] || written[other] != header[other])
        what += ", after " + options.columns.source + " renamed columns";
      throw InputError(source, place, what);
    }
    if (text::lowercase(header[c]) == "time") {
      if (time_column != header.size()) {
        throw InputError(
            source, place,
            "two time columns, '" + written[time_column] + "' and '" + written[c] + "'");
      }
      time_column = c;
    }
  }
  if (time_column == header.size()) {
    std::string what = "header has no 'time' column (seconds); its " +
                       std::to_string(header.size()) + " column" + (header.size() == 1 ? "" : "s") +
                       ", separated by " + shown_separator(form.separator) + ", are ";
    for (std::size_t c = 0; c < header.size() && c < 6; ++c)
      what += (c ? ", '" : "'") + written[c] + "'";
    if (header.size() > 6) what += ", ...";
    for (const std::string& name : written) {
      if (text::lowercase(name).rfind("time", 0) == 0 || text::lowercase(name) == "t") {
        what +=
            "; if '" + name + "' is the time, map it with --columns (\"" + name + "\": \"time\")";
        break;
      }
    }
    throw InputError(source, place, what);
  }
  form.time_column = written[time_column];

  GloveTake take;
  take.name = path.stem().string();
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (c != time_column) take.sensors.push_back(header[c]);
  }

  // The body in runs of whole lines, one per thread: count the data lines of each (so every
  // run knows where its frames go), then parse them into the columns.
  const std::size_t body_bytes = static_cast<std::size_t>(end - body);
  const std::size_t runs = std::clamp<std::size_t>(
      std::min<std::size_t>(options.threads, body_bytes / kBytesPerThread), 1, 64);
  std::vector<Chunk> chunks(runs);
  const char* at = body;
  for (std::size_t r = 0; r < runs; ++r) {
    chunks[r].begin = at;
    if (r + 1 == runs) {
      at = end;
    } else {
      const char* cut = std::max(at, body + body_bytes * (r + 1) / runs);
      const void* stop = std::memchr(cut, '\n', static_cast<std::size_t>(end - cut));
      at = stop ? static_cast<const char*>(stop) + 1 : end;
    }
    chunks[r].end = at;
  }
  const BodyParser parser(source, written, time_column, form.separator, take);
  run_each(runs, [&](std::size_t r) { parser.count(chunks[r]); });
  std::size_t frames = 0;
  std::size_t next_line = line_number + 1;
  for (Chunk& chunk : chunks) {
    chunk.first_line = next_line;
    chunk.first_data_line += next_line;
    chunk.first_frame = frames;
    next_line += chunk.lines;
    frames += chunk.frames;
  }
  if (frames == 0)
    throw InputError(source, line_place(next_line - 1), "no samples after the header");
  take.times_s.resize(frames);
  take.values.resize(frames * take.sensors.size());
  run_each(runs, [&](std::size_t r) {
    try {
      parser.parse(chunks[r]);
    } catch (...) {
      chunks[r].error = std::current_exception();
    }
  });
  // The first error in the file: a run's own, or time going back where two runs meet (on the
  // run's first data line: before any error of the run on a later line).
  for (std::size_t r = 0; r < runs; ++r) {
    const Chunk& chunk = chunks[r];
    const bool own_error_later = !chunk.error || chunk.error_line > chunk.first_data_line;
    if (chunk.first_frame > 0 && chunk.first_time_read && own_error_later &&
        take.times_s[chunk.first_frame] < take.times_s[chunk.first_frame - 1]) {
      parser.throw_goes_back(chunk.first_data_line, take.times_s[chunk.first_frame],
                             take.times_s[chunk.first_frame - 1]);
    }
    if (chunk.error) std::rethrow_exception(chunk.error);
    form.decimal_comma = form.decimal_comma || chunk.decimal_comma;
  }

  // The time column's unit: given, or seconds unless the steps say otherwise.
  form.time_unit = options.time_unit.value_or(TimeUnit::s);
  if (!options.time_unit) {
    if (const auto unit = looks_like_time_unit(take.times_s)) {
      std::vector<double> steps;
      for (std::size_t f = 1; f < take.frame_count(); ++f) {
        if (take.times_s[f] > take.times_s[f - 1])
          steps.push_back(take.times_s[f] - take.times_s[f - 1]);
      }
      std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
      const double step = steps[steps.size() / 2];
      std::ostringstream what;
      what << std::setprecision(4) << "time steps of " << step << " (median) read as seconds are a "
           << 1.0 / step << " Hz glove and a " << take.times_s.back() - take.times_s.front()
           << " s take; they look like " << time_unit_name(*unit) << " ("
           << 1.0 / (step * seconds_per(*unit)) << " Hz): give --time-unit "
           << time_unit_name(*unit) << " (or --time-unit s if they are seconds)";
      throw InputError(source, line_place(form.header_line, form.time_column), what.str());
    }
  }
  if (form.time_unit != TimeUnit::s) {
    const double scale = seconds_per(form.time_unit);
    for (double& t : take.times_s) t *= scale;
  }
  if (form_out) *form_out = std::move(form);
  return take;
}

std::optional<TimeUnit> looks_like_time_unit(std::span<const double> times_s) {
  std::vector<double> steps;
  for (std::size_t f = 1; f < times_s.size(); ++f) {
    if (times_s[f] > times_s[f - 1]) steps.push_back(times_s[f] - times_s[f - 1]);
  }
  if (steps.empty()) return std::nullopt;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const double step = steps[steps.size() / 2];
  if (step >= 1.0 && step <= 100.0) return TimeUnit::ms;  // 10..1000 Hz
  if (step >= 500.0 && step <= 1e5) return TimeUnit::us;  // 10..2000 Hz
  return std::nullopt;
}

const char* time_unit_name(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::s:
      return "s";
    case TimeUnit::ms:
      return "ms";
    case TimeUnit::us:
      return "us";
  }
  return "s";
}

double seconds_per(TimeUnit unit) {
  return unit == TimeUnit::ms ? 1e-3 : unit == TimeUnit::us ? 1e-6 : 1.0;
}

const char* separator_name(char separator) {
  return separator == ';' ? "semicolon" : separator == '\t' ? "tab" : "comma";
}

ColumnMap read_column_map(const std::filesystem::path& path) {
  using importers::json;
  const importers::JsonReader reader(path);
  const json root = reader.parse();
  reader.format(root, "glovebake-columns/1");
  reader.only_keys(root, "", {"format", "columns"});
  const json& columns = reader.object(reader.member(root, "", "columns"), "/columns");
  ColumnMap map;
  map.source = path.string();
  for (auto it = columns.begin(); it != columns.end(); ++it) {
    const std::string pointer = "/columns/" + it.key();
    if (it.key().empty()) reader.fail(pointer, "an empty column name");
    std::string ours = reader.string(it.value(), pointer);
    for (const auto& [theirs, mapped] : map.columns) {
      if (mapped == ours) {
        reader.fail(pointer,
                    "\"" + it.key() + "\" and \"" + theirs + "\" both map to \"" + ours + "\"");
      }
    }
    map.columns.emplace_back(it.key(), std::move(ours));
  }
  if (map.columns.empty()) reader.fail("/columns", "no columns");
  return map;
}

GloveTake select_sensors(GloveTake take, std::span<const std::string> sensors,
                         const std::string& source) {
  if (std::equal(take.sensors.begin(), take.sensors.end(), sensors.begin(), sensors.end()))
    return take;
  GloveTake out;
  out.name = take.name;
  out.times_s = take.times_s;
  out.sensors.assign(sensors.begin(), sensors.end());
  out.values.reserve(sensors.size() * take.frame_count());
  std::vector<std::string> missing;
  for (const std::string& name : sensors) {
    auto it = std::find(take.sensors.begin(), take.sensors.end(), name);
    if (it == take.sensors.end()) {
      missing.push_back(name);
      continue;
    }
    auto column = take.channel(static_cast<std::size_t>(it - take.sensors.begin()));
    out.values.insert(out.values.end(), column.begin(), column.end());
  }
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError(source, "header",
                     "missing sensor column" + std::string(missing.size() > 1 ? "s " : " ") + list);
  }
  return out;
}

std::vector<double> hold_vector(const GloveTake& take,
                                std::optional<std::pair<double, double>> window,
                                const std::string& source) {
  std::vector<double> result(take.sensor_count());
  std::vector<double> samples;
  for (std::size_t s = 0; s < take.sensor_count(); ++s) {
    samples.clear();
    auto column = take.channel(s);
    for (std::size_t f = 0; f < take.frame_count(); ++f) {
      const double t = take.times_s[f];
      if (window && (t < window->first || t > window->second)) continue;
      if (!std::isnan(column[f])) samples.push_back(column[f]);
    }
    if (samples.empty()) {
      std::string where = window ? "in the window [" + text::format_exact(window->first) + ", " +
                                       text::format_exact(window->second) + "] s"
                                 : "in the file";
      throw InputError(source, "column '" + take.sensors[s] + "'", "no sample " + where);
    }
    // Median: robust to the odd glitch during a hold.
    const std::size_t mid = samples.size() / 2;
    std::nth_element(samples.begin(), samples.begin() + mid, samples.end());
    double median = samples[mid];
    if (samples.size() % 2 == 0) {
      median = 0.5 * (median + *std::max_element(samples.begin(), samples.begin() + mid));
    }
    result[s] = median;
  }
  return result;
}

}  // namespace glovebake
