#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/errors.h"
#include "importers/read_markers.h"
#include "tests/importers/marker_address_limit.h"
#include "tests/test_data.h"

namespace glovebake {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

constexpr std::uint8_t kIntel = 84, kDec = 85, kMips = 86;

// ---- Encoding for the three processor types --------------------------------------------------

void put16(Bytes& b, std::size_t at, std::uint16_t v, std::uint8_t cpu) {
  if (cpu == kMips) {
    b[at] = std::uint8_t(v >> 8), b[at + 1] = std::uint8_t(v);
  } else {
    b[at] = std::uint8_t(v), b[at + 1] = std::uint8_t(v >> 8);
  }
}
std::uint16_t get16(const Bytes& b, std::size_t at, std::uint8_t cpu) {
  return cpu == kMips ? std::uint16_t(b[at] << 8 | b[at + 1])
                      : std::uint16_t(b[at + 1] << 8 | b[at]);
}

// IEEE single to VAX F_floating: same fraction, exponent + 2 (VAX has bias 128 and a 0.1f
// mantissa, so VAX(e+2) = IEEE(e)), stored as two little-endian words, high word first.
void put_real(Bytes& b, std::size_t at, float v, std::uint8_t cpu) {
  std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
  if (cpu == kDec) {
    if ((bits & 0x7fffffffu) != 0) {
      const std::uint32_t exponent = (bits >> 23) & 0xffu;
      assert(exponent != 0 && exponent < 254 && "no denormals, NaN or huge values in DEC tests");
      bits = (bits & 0x807fffffu) | (exponent + 2) << 23;
    } else {
      bits = 0;
    }
    put16(b, at, std::uint16_t(bits >> 16), cpu);
    put16(b, at + 2, std::uint16_t(bits), cpu);
    return;
  }
  if (cpu == kMips) {
    for (int i = 0; i < 4; ++i) b[at + i] = std::uint8_t(bits >> (24 - 8 * i));
  } else {
    for (int i = 0; i < 4; ++i) b[at + i] = std::uint8_t(bits >> (8 * i));
  }
}
float get_real_intel(const Bytes& b, std::size_t at) {
  std::uint32_t bits = 0;
  for (int i = 0; i < 4; ++i) bits |= std::uint32_t(b[at + i]) << (8 * i);
  return std::bit_cast<float>(bits);
}

// ---- A small C3D writer -----------------------------------------------------------------------

struct Param {
  std::string group, name;
  int type;  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;
  std::vector<double> numbers;  // for numeric types
  std::string chars;            // for char type, dims[0] * rest bytes
};

Param ints(std::string group, std::string name, std::vector<double> values, bool array = false) {
  Param p{std::move(group), std::move(name), 2, {}, std::move(values), {}};
  if (array || p.numbers.size() != 1) p.dims = {int(p.numbers.size())};
  return p;
}
Param real(std::string group, std::string name, double value) {
  return Param{std::move(group), std::move(name), 4, {}, {value}, {}};
}
Param text(std::string group, std::string name, const std::vector<std::string>& strings) {
  std::size_t length = 0;
  for (const auto& s : strings) length = std::max(length, s.size());
  Param p{std::move(group), std::move(name), -1, {int(length), int(strings.size())}, {}, {}};
  for (const auto& s : strings) p.chars += s + std::string(length - s.size(), ' ');
  return p;
}

struct C3dSpec {
  std::uint8_t cpu = kIntel;
  double scale = -0.1;  // < 0: float storage
  double rate_hz = 100.0;
  int first_frame = 1;
  std::vector<std::string> labels = {"Wrist", "Index", "Thumb"};
  std::string units = "mm";
  int analog_channels = 2;
  int analog_samples = 3;  // per point frame
  // [frame][point] = x, y, z, residual (float storage: as stored; int storage: int16 values)
  std::vector<std::vector<std::array<double, 4>>> frames;
  std::vector<Param> extra;  // appended after the standard parameters
  bool standard_params = true;
  // Block count written in the parameter header (byte 514); unset: the blocks the records take.
  std::optional<int> declared_parameter_blocks;
};

C3dSpec default_spec() {
  C3dSpec spec;
  for (int f = 0; f < 4; ++f) {
    std::vector<std::array<double, 4>> points;
    for (int m = 0; m < 3; ++m) {
      // Multiples of 1/8: exact in float, in int16 × 0.125 and after any byte order.
      points.push_back({f * 10.0 + m + 0.125, -200.0 + m * 0.5, 1000.0 - f * 0.25, 8.0});
    }
    if (f == 2) points[1][3] = -1.0;  // missing
    spec.frames.push_back(points);
  }
  return spec;
}

Bytes build_c3d(const C3dSpec& spec) {
  const bool floats = spec.scale < 0;
  const std::size_t element = floats ? 4 : 2;
  const int points = int(spec.labels.size());
  const int analog = spec.analog_channels * spec.analog_samples;
  std::vector<Param> params;
  if (spec.standard_params) {
    params.push_back(ints("POINT", "USED", {double(points)}));
    params.push_back(real("POINT", "SCALE", spec.scale));
    params.push_back(real("POINT", "RATE", spec.rate_hz));
    params.push_back(ints("POINT", "FRAMES", {double(spec.frames.size())}));
    params.push_back(text("POINT", "LABELS", spec.labels));
    params.push_back(text("POINT", "UNITS", {spec.units}));
    params.push_back(ints("ANALOG", "USED", {double(spec.analog_channels)}));
    params.push_back(real("ANALOG", "RATE", spec.rate_hz * spec.analog_samples));
  }
  for (const Param& p : spec.extra) params.push_back(p);

  // Parameter section body, records chained by offsets.
  std::vector<std::string> groups;
  for (const Param& p : params) {
    if (std::find(groups.begin(), groups.end(), p.group) == groups.end()) groups.push_back(p.group);
  }
  Bytes body;
  auto record = [&](const std::string& name, int id, const Bytes& payload) {
    body.push_back(std::uint8_t(name.size()));
    body.push_back(std::uint8_t(std::int8_t(id)));
    body.insert(body.end(), name.begin(), name.end());
    const std::size_t offset_at = body.size();
    body.resize(body.size() + 2);
    body.insert(body.end(), payload.begin(), payload.end());
    body.push_back(0);  // empty description
    put16(body, offset_at, std::uint16_t(body.size() - offset_at), spec.cpu);
  };
  for (std::size_t g = 0; g < groups.size(); ++g) record(groups[g], -int(g + 1), {});
  for (const Param& p : params) {
    const int id = int(std::find(groups.begin(), groups.end(), p.group) - groups.begin()) + 1;
    Bytes payload{std::uint8_t(std::int8_t(p.type)), std::uint8_t(p.dims.size())};
    for (int d : p.dims) payload.push_back(std::uint8_t(d));
    if (p.type == -1) {
      payload.insert(payload.end(), p.chars.begin(), p.chars.end());
    } else {
      for (double v : p.numbers) {
        const std::size_t at = payload.size();
        payload.resize(at + std::size_t(std::abs(p.type)));
        if (p.type == 1) payload[at] = std::uint8_t(v);
        if (p.type == 2) put16(payload, at, std::uint16_t(std::int16_t(v)), spec.cpu);
        if (p.type == 4) put_real(payload, at, float(v), spec.cpu);
      }
    }
    record(p.name, id, payload);
  }
  body.push_back(0);  // terminator: name length 0
  body.push_back(0);

  const std::size_t parameter_blocks = (4 + body.size() + 511) / 512;
  const std::size_t data_block = 2 + parameter_blocks;
  const std::size_t frame_bytes = (points * 4 + analog) * element;
  Bytes file((data_block - 1) * 512 + spec.frames.size() * frame_bytes, 0);
  // Header.
  file[0] = 2;
  file[1] = 0x50;
  put16(file, 2, std::uint16_t(points), spec.cpu);
  put16(file, 4, std::uint16_t(analog), spec.cpu);
  put16(file, 6, std::uint16_t(spec.first_frame), spec.cpu);
  put16(file, 8, std::uint16_t(spec.first_frame + spec.frames.size() - 1), spec.cpu);
  put_real(file, 12, float(spec.scale), spec.cpu);
  put16(file, 16, std::uint16_t(data_block), spec.cpu);
  put16(file, 18, std::uint16_t(spec.analog_samples), spec.cpu);
  put_real(file, 20, float(spec.rate_hz), spec.cpu);
  // Parameter section.
  file[512 + 0] = 1;
  file[512 + 1] = 0x50;
  file[512 + 2] = std::uint8_t(spec.declared_parameter_blocks.value_or(int(parameter_blocks)));
  file[512 + 3] = spec.cpu;
  std::copy(body.begin(), body.end(), file.begin() + 516);
  // POINT:DATA_START goes in as an extra parameter only when a test asks; the header has it.
  // Data: points then analog samples (a recognisable ramp) per frame.
  std::size_t at = (data_block - 1) * 512;
  for (std::size_t f = 0; f < spec.frames.size(); ++f) {
    for (const auto& point : spec.frames[f]) {
      for (double v : point) {
        if (floats) {
          put_real(file, at, float(v), spec.cpu);
        } else {
          put16(file, at, std::uint16_t(std::int16_t(v)), spec.cpu);
        }
        at += element;
      }
    }
    for (int a = 0; a < analog; ++a) {
      if (floats) {
        put_real(file, at, float(1000 + a), spec.cpu);
      } else {
        put16(file, at, std::uint16_t(1000 + a), spec.cpu);
      }
      at += element;
    }
  }
  return file;
}

// ---- Re-encoding an Intel file for DEC or MIPS ------------------------------------------------

// Rewrites every multi-byte value the reader looks at: header words 2-12, every parameter's
// offset word and numeric data, and the data section. Walks the records the way the standard
// describes them (independently of the reader under test).
Bytes transcode(const Bytes& intel, std::uint8_t cpu) {
  Bytes out = intel;
  auto word = [&](std::size_t at) { put16(out, at, get16(intel, at, kIntel), cpu); };
  auto real = [&](std::size_t at) { put_real(out, at, get_real_intel(intel, at), cpu); };
  for (std::size_t at : {2, 4, 6, 8, 10, 16, 18}) word(at);
  real(12);
  real(20);
  const std::size_t start = (intel[0] - 1) * 512;
  out[start + 3] = cpu;
  std::size_t pos = start + 4;
  while (true) {
    const int length = std::abs(int(std::int8_t(intel[pos])));
    if (length == 0) break;
    const int id = std::int8_t(intel[pos + 1]);
    const std::string name(intel.begin() + pos + 2, intel.begin() + pos + 2 + length);
    const std::size_t offset_at = pos + 2 + length;
    const int next = std::int16_t(get16(intel, offset_at, kIntel));
    word(offset_at);
    if (id > 0) {
      const int type = std::int8_t(intel[offset_at + 2]);
      const int rank = intel[offset_at + 3];
      std::size_t count = 1;
      for (int d = 0; d < rank; ++d) count *= intel[offset_at + 4 + d];
      const std::size_t data = offset_at + 4 + rank;
      for (std::size_t i = 0; i < count; ++i) {
        if (type == 2) word(data + 2 * i);
        if (type == 4) real(data + 4 * i);
      }
    }
    if (next == 0) break;
    pos = offset_at + next;
  }
  const std::size_t data_start = (get16(intel, 16, kIntel) - 1) * 512;
  const std::size_t element = get_real_intel(intel, 12) < 0 ? 4 : 2;  // header POINT:SCALE
  const std::size_t frames = get16(intel, 8, kIntel) - get16(intel, 6, kIntel) + 1;
  const std::size_t per_frame = get16(intel, 2, kIntel) * 4 + get16(intel, 4, kIntel);
  for (std::size_t i = 0; i < frames * per_frame; ++i) {
    const std::size_t at = data_start + i * element;
    element == 4 ? real(at) : word(at);
  }
  return out;
}

// ---- Finding records in a built file ---------------------------------------------------------

// One record of an Intel file's parameter section as the standard describes it (walked
// independently of the reader under test): where it starts and where its data ends.
struct Record {
  std::size_t offset = 0;
  int id = 0;  // < 0: group
  std::string name;
  std::size_t data_end = 0;  // one past its data (group: past its offset word)
};

std::vector<Record> records(const Bytes& file) {
  std::vector<Record> out;
  std::size_t pos = (file[0] - 1) * 512 + 4;
  while (true) {
    const int length = std::abs(int(std::int8_t(file[pos])));
    if (length == 0) break;
    Record r{pos, std::int8_t(file[pos + 1]),
             std::string(file.begin() + pos + 2, file.begin() + pos + 2 + length), 0};
    const std::size_t offset_at = pos + 2 + length;
    const int next = std::int16_t(get16(file, offset_at, kIntel));
    r.data_end = offset_at + 2;
    if (r.id > 0) {
      const int type = std::int8_t(file[offset_at + 2]);
      const int rank = file[offset_at + 3];
      std::size_t count = 1;
      for (int d = 0; d < rank; ++d) count *= file[offset_at + 4 + d];
      r.data_end = offset_at + 4 + rank + count * std::size_t(std::abs(type));
    }
    out.push_back(r);
    if (next == 0) break;
    pos = offset_at + next;
  }
  return out;
}

// Offsets of the records named `name` (group id `group`, 1 = the builder's first group, POINT).
std::vector<std::size_t> record_offsets(const Bytes& file, const std::string& name, int group = 1) {
  std::vector<std::size_t> offsets;
  for (const Record& r : records(file)) {
    if (r.name == name && r.id == group) offsets.push_back(r.offset);
  }
  return offsets;
}

std::size_t records_end(const Bytes& file) {
  std::size_t end = 0;
  for (const Record& r : records(file)) end = std::max(end, r.data_end);
  return end;
}

// ---- Fixture ----------------------------------------------------------------------------------

class ReadC3dTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("glovebake-read-c3d-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path save(const Bytes& bytes, const std::string& name = "in.c3d") {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    return path;
  }
  MarkerData read(const Bytes& bytes) { return read_c3d(save(bytes)); }
  // The prefix of every warning about the file save() wrote: "<path>:".
  std::string in_c3d() const { return (dir_ / "in.c3d").string() + ":"; }

  // Asserts an InputError whose place and detail contain the given fragments.
  void expect_error(const Bytes& bytes, const std::string& place, const std::string& detail) {
    const fs::path path = save(bytes);
    try {
      read_c3d(path);
      ADD_FAILURE() << "no InputError (expected " << place << ": " << detail << ")";
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), path.string());
      EXPECT_NE(e.place().find(place), std::string::npos) << e.what();
      EXPECT_NE(e.detail().find(detail), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
};

void expect_identical(const MarkerData& a, const MarkerData& b) {
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.rate_hz, b.rate_hz);
  EXPECT_EQ(a.first_frame, b.first_frame);
  EXPECT_EQ(a.source_units, b.source_units);
  EXPECT_EQ(a.times_s, b.times_s);
  ASSERT_EQ(a.positions_mm.size(), b.positions_mm.size());
  for (std::size_t i = 0; i < a.positions_mm.size(); ++i) {
    ASSERT_EQ(is_missing(a.positions_mm[i]), is_missing(b.positions_mm[i])) << "sample " << i;
    if (!is_missing(a.positions_mm[i])) {
      ASSERT_EQ(a.positions_mm[i], b.positions_mm[i]) << "sample " << i;
    }
  }
}

// ---- Real files -------------------------------------------------------------------------------

TEST_F(ReadC3dTest, Eb015IntegerAndFloatDecodeTheSameTrial) {
  const MarkerData ints = read_c3d(testing::test_data("c3d/Eb015pi.c3d"));
  const MarkerData reals = read_c3d(testing::test_data("c3d/Eb015pr.c3d"));
  ASSERT_EQ(ints.marker_count(), 26u);
  ASSERT_EQ(ints.frame_count(), 450u);
  EXPECT_EQ(ints.rate_hz, 50.0);
  EXPECT_EQ(ints.first_frame, 1);
  EXPECT_EQ(ints.source_units, "mm");
  EXPECT_EQ(ints.labels.front(), "RFT1");
  EXPECT_EQ(ints.labels[22], "PV1");
  EXPECT_EQ(ints.labels.back(), "pv4");
  EXPECT_EQ(ints.times_s[449], 449.0 / 50.0);
  EXPECT_EQ(ints.labels, reals.labels);
  EXPECT_EQ(reals.rate_hz, 50.0);
  EXPECT_TRUE(ints.warnings.empty()) << ints.warnings.front();
  EXPECT_TRUE(reals.warnings.empty()) << reals.warnings.front();
  ASSERT_EQ(reals.positions_mm.size(), ints.positions_mm.size());

  // The float variant was made from the integer one: each stored float is the int16 value times
  // POINT:SCALE (0.0833333 mm) rounded to float, so the two agree to float rounding — half a
  // float ulp, |x| × 2^-24 (<= 1.5e-4 mm at the largest coordinate, 2484 mm) — far inside the
  // int16 quantisation step of 0.083 mm that would bound the difference if the floats had been
  // the original data.
  std::size_t present = 0, missing = 0;
  for (std::size_t i = 0; i < ints.positions_mm.size(); ++i) {
    const Eigen::Vector3d& a = ints.positions_mm[i];
    const Eigen::Vector3d& b = reals.positions_mm[i];
    ASSERT_EQ(is_missing(a), is_missing(b)) << "sample " << i;
    if (is_missing(a)) {
      ++missing;
      continue;
    }
    ++present;
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(static_cast<float>(a[k]), b[k]) << "sample " << i << " axis " << k;
      ASSERT_LE(std::abs(a[k] - b[k]), std::abs(a[k]) * 0x1p-24) << "sample " << i;
    }
  }
  EXPECT_GT(present, 10000u);
  EXPECT_GT(missing, 0u) << "the trial has gaps (negative residual words)";
}

TEST_F(ReadC3dTest, KinematicsRacingStaticIsMetresWithNaNGaps) {
  const MarkerData data = read_c3d(testing::test_data("c3d/kinematics_racing_static.c3d"));
  ASSERT_EQ(data.marker_count(), 41u);
  ASSERT_EQ(data.frame_count(), 700u);
  EXPECT_EQ(data.source_units, "m");
  EXPECT_NEAR(data.rate_hz, 69.9, 1e-5);
  EXPECT_TRUE(data.warnings.empty()) << data.warnings.front();
  for (const char* label : {"GloveL1", "GloveL2", "GloveL3", "GloveR1", "GloveR2", "GloveR3",
                            "ArmR1", "ArmR2", "ArmR3", "ForearmR1", "ForearmR2", "ForearmR3"}) {
    EXPECT_GE(data.find(label), 0) << label;
  }
  // Metres were scaled: raw float × 1000 exactly, and a body in a wheelchair lies within a few
  // metres of the origin, i.e. coordinates of hundreds to thousands of mm.
  const Bytes raw = testing::test_data_bytes("c3d/kinematics_racing_static.c3d");
  const std::size_t data_start = (raw[16] | raw[17] << 8) - 1;
  double largest_mm = 0;
  std::size_t missing = 0;
  for (std::size_t f = 0; f < data.frame_count(); ++f) {
    for (std::size_t m = 0; m < data.marker_count(); ++m) {
      const Eigen::Vector3d& p = data.at(f, m);
      const std::size_t at = data_start * 512 + (f * 41 + m) * 16;
      const float x_m = get_real_intel(raw, at);
      if (is_missing(p)) {
        ++missing;
        EXPECT_TRUE(p.array().isNaN().all());
        continue;
      }
      ASSERT_EQ(p.x(), double(x_m) * 1000.0);
      largest_mm = std::max(largest_mm, p.cwiseAbs().maxCoeff());
    }
  }
  EXPECT_GT(missing, 0u);
  EXPECT_GT(largest_mm, 100.0);
  EXPECT_LT(largest_mm, 10000.0);
  // A marker missing in frame 0 (first label, NaN in the file) stays missing.
  EXPECT_TRUE(std::isnan(get_real_intel(raw, data_start * 512)));
  EXPECT_TRUE(is_missing(data.at(0, 0)));
}

TEST_F(ReadC3dTest, MyCubeIsOneFrame) {
  const MarkerData data = read_c3d(testing::test_data("c3d/MyCube.c3d"));
  EXPECT_EQ(data.marker_count(), 14u);
  ASSERT_EQ(data.frame_count(), 1u);
  EXPECT_EQ(data.times_s[0], 0.0);
  EXPECT_EQ(data.labels.back(), "CC3");
  EXPECT_TRUE(data.warnings.empty()) << data.warnings.front();
  for (const Eigen::Vector3d& p : data.positions_mm) EXPECT_FALSE(is_missing(p));
}

TEST_F(ReadC3dTest, RealFilesReencodedForDecAndMipsDecodeIdentically) {
  for (const char* name : {"Eb015pi.c3d", "Eb015pr.c3d", "MyCube.c3d"}) {
    SCOPED_TRACE(name);
    const Bytes intel = testing::test_data_bytes("c3d/" + std::string(name));
    const MarkerData reference = read(intel);
    for (std::uint8_t cpu : {kDec, kMips}) {
      SCOPED_TRACE(int(cpu));
      const Bytes other = transcode(intel, cpu);
      ASSERT_NE(other, intel);
      expect_identical(reference, read(other));
    }
  }
}

TEST_F(ReadC3dTest, ExtensionDispatch) {
  fs::copy_file(testing::test_data("c3d/MyCube.c3d"), dir_ / "CUBE.C3D");
  EXPECT_EQ(read_markers(dir_ / "CUBE.C3D").marker_count(), 14u);
}

// ---- Synthesised files: every processor type and storage format --------------------------------

TEST_F(ReadC3dTest, AllProcessorsAndStorageFormatsDecodeTheSameValues) {
  C3dSpec spec = default_spec();
  spec.first_frame = 7;
  const MarkerData expected_float = read(build_c3d(spec));
  ASSERT_EQ(expected_float.frame_count(), 4u);
  EXPECT_EQ(expected_float.first_frame, 7);
  EXPECT_EQ(expected_float.rate_hz, 100.0);
  EXPECT_EQ(expected_float.times_s, (std::vector<double>{0.0, 0.01, 0.02, 0.03}));
  EXPECT_EQ(expected_float.labels, spec.labels);
  EXPECT_EQ(expected_float.at(3, 2), Eigen::Vector3d(32.125, -199.0, 999.25));
  EXPECT_TRUE(is_missing(expected_float.at(2, 1)));
  EXPECT_FALSE(is_missing(expected_float.at(2, 0)));
  EXPECT_TRUE(expected_float.warnings.empty()) << expected_float.warnings.front();

  // int16 storage with scale 0.125: the same millimetres from integers x / 0.125.
  C3dSpec int_spec = spec;
  int_spec.scale = 0.125;
  for (auto& frame : int_spec.frames) {
    for (auto& p : frame) {
      for (int k = 0; k < 3; ++k) p[k] /= 0.125;
    }
  }
  for (std::uint8_t cpu : {kIntel, kDec, kMips}) {
    SCOPED_TRACE(int(cpu));
    spec.cpu = cpu;
    int_spec.cpu = cpu;
    expect_identical(expected_float, read(build_c3d(spec)));
    expect_identical(expected_float, read(build_c3d(int_spec)));
  }
}

TEST_F(ReadC3dTest, AnalogSamplesAreSkipped) {
  for (int channels : {0, 1, 5}) {
    for (int samples : {1, 4}) {
      C3dSpec spec = default_spec();
      spec.analog_channels = channels;
      spec.analog_samples = samples;
      const MarkerData data = read(build_c3d(spec));
      EXPECT_EQ(data.at(3, 2), Eigen::Vector3d(32.125, -199.0, 999.25))
          << channels << " channels × " << samples;
    }
  }
}

TEST_F(ReadC3dTest, UnitsAndLabelContinuation) {
  C3dSpec spec = default_spec();
  spec.units = "m";
  EXPECT_EQ(read(build_c3d(spec)).at(0, 0), Eigen::Vector3d(125, -200000, 1000000));
  spec.units = "cm";
  spec.scale = 0.5;  // int16 × 0.5 cm
  for (auto& frame : spec.frames) {
    for (auto& p : frame) p = {4, -6, 8, 0};
  }
  const MarkerData cm = read(build_c3d(spec));
  EXPECT_EQ(cm.source_units, "cm");
  EXPECT_EQ(cm.at(1, 1), Eigen::Vector3d(20, -30, 40));

  // Labels beyond the first parameter continue in POINT:LABELS2.
  spec = default_spec();
  spec.standard_params = false;
  spec.extra = {ints("POINT", "USED", {3}),          real("POINT", "SCALE", -1),
                real("POINT", "RATE", 100),          text("POINT", "LABELS", {"Wrist", "Index"}),
                text("POINT", "LABELS2", {"Thumb"}), ints("ANALOG", "USED", {2}),
                real("ANALOG", "RATE", 300)};
  const MarkerData split = read(build_c3d(spec));
  EXPECT_EQ(split.labels, (std::vector<std::string>{"Wrist", "Index", "Thumb"}));
  EXPECT_EQ(split.source_units, "mm") << "no POINT:UNITS: the C3D default";
}

// ---- Malformed files --------------------------------------------------------------------------

TEST_F(ReadC3dTest, TruncatedFiles) {
  const Bytes good = testing::test_data_bytes("c3d/Eb015pi.c3d");
  expect_error(Bytes(good.begin(), good.begin() + 100), "byte 0", "the header block");
  expect_error(Bytes(good.begin(), good.begin() + 514), "byte 512", "the parameter section header");
  // Cut inside the parameters: POINT:LABELS (record at 1402, 4 × 32 characters from byte 1416)
  // crosses the end; named at its last dimension byte.
  expect_error(
      Bytes(good.begin(), good.begin() + 1500), "byte 1415 (parameter LABELS)",
      "data size exceeds the end of the file (128 bytes from byte 1416, the file has 1500)");
  // Data: 26 points × 4 + 64 analog = 168 int16 = 336 bytes per frame from byte 5120.
  expect_error(Bytes(good.begin(), good.begin() + 5120 + 336 * 40 + 17), "frame 41, byte 18560",
               "file is truncated");
  expect_error(Bytes(good.begin(), good.begin() + 5120), "frame 1, byte 5120", "truncated");
  expect_error(Bytes(), "byte 0", "the header block");
}

TEST_F(ReadC3dTest, WrongHeaderAndParameterHeader) {
  Bytes bytes = build_c3d(default_spec());
  Bytes bad = bytes;
  bad[1] = 0x51;
  expect_error(bad, "byte 1", "not a C3D file");
  bad = bytes;
  bad[0] = 1;
  expect_error(bad, "byte 0", "parameter section starts at block 1");
  bad = bytes;
  bad[0] = 200;
  expect_error(bad, "byte", "the parameter section header");
  bad = bytes;
  bad[515] = 87;
  expect_error(bad, "byte 515", "unknown processor type 87");
  // The parameter header's block count (byte 514) is not needed to read the records: a wrong
  // one is read past with a warning (ParameterSectionLongerThanItsBlockCount).
}

TEST_F(ReadC3dTest, AbsurdParameterCountsAndRecords) {
  C3dSpec spec = default_spec();
  Param huge = text("POINT", "DESCRIPTIONS", {"x"});
  huge.dims = {255, 255, 255};  // claims 16 MB of text in a file of 2 KB
  spec.extra = {huge};
  expect_error(build_c3d(spec), "parameter DESCRIPTIONS", "data size exceeds the end of the file");
  huge.dims = {255, 255};  // 65 KB: caught once the product passes the file's size
  spec.extra = {huge};
  expect_error(build_c3d(spec), "parameter DESCRIPTIONS", "data size exceeds the end of the file");

  spec = default_spec();
  Param rank = ints("POINT", "ODD", {1});
  rank.dims = {1, 1, 1, 1, 1, 1, 1, 1};  // 8 dimensions
  spec.extra = {rank};
  expect_error(build_c3d(spec), "parameter ODD", "8 dimensions");

  spec = default_spec();
  Param type = ints("POINT", "ODD", {1});
  type.type = 3;
  spec.extra = {type};
  expect_error(build_c3d(spec), "parameter ODD", "unknown data type 3");

  // POINT:USED = 30000 points cannot fit: truncated, not a 30000 × frames allocation first.
  spec = default_spec();
  spec.standard_params = false;
  spec.extra = {ints("POINT", "USED", {30000}), real("POINT", "SCALE", -1),
                real("POINT", "RATE", 100), text("POINT", "LABELS", {"a", "b", "c"})};
  spec.analog_channels = 0;
  expect_error(build_c3d(spec), "frame 1", "file is truncated");

  // Last frame 65535 in the header: 65535 frames do not fit.
  Bytes bytes = build_c3d(default_spec());
  put16(bytes, 8, 65535, kIntel);
  expect_error(bytes, "frame 5", "65535 frames");
  put16(bytes, 6, 65535, kIntel);
  put16(bytes, 8, 3, kIntel);
  expect_error(bytes, "byte 8", "before first frame");

  // A record pointing backwards would loop forever.
  bytes = build_c3d(default_spec());
  const std::size_t offset_at = 516 + 2 + 5;  // first record: group "POINT"
  put16(bytes, offset_at, std::uint16_t(-7), kIntel);
  expect_error(bytes, "byte 523", "points backwards");
}

TEST_F(ReadC3dTest, BadParameterValues) {
  auto with = [](std::vector<Param> params) {
    C3dSpec spec = default_spec();
    spec.standard_params = false;
    spec.extra = std::move(params);
    return build_c3d(spec);
  };
  const Param used = ints("POINT", "USED", {3});
  const Param scale = real("POINT", "SCALE", -0.1);
  const Param rate = real("POINT", "RATE", 100);
  const Param labels = text("POINT", "LABELS", {"Wrist", "Index", "Thumb"});
  const Param analog_used = ints("ANALOG", "USED", {2});
  const Param analog_rate = real("ANALOG", "RATE", 300);
  expect_error(with({used, real("POINT", "SCALE", 0), rate, labels, analog_used, analog_rate}),
               "POINT:SCALE", "must be finite and non-zero");
  expect_error(with({used, scale, real("POINT", "RATE", NAN), labels, analog_used, analog_rate}),
               "POINT:RATE", "must be finite");
  expect_error(
      with({used, scale, rate, labels, analog_used, analog_rate, text("POINT", "UNITS", {"inch"})}),
      "parameter POINT:UNITS", "unknown unit \"inch\"");
  expect_error(with({used, scale, rate, text("POINT", "LABELS", {"Wrist", "Index"}), analog_used,
                     analog_rate}),
               "POINT:LABELS", "only 2 labels for 3 points");
  expect_error(with({used, scale, rate, analog_used, analog_rate}), "byte 512", "no POINT:LABELS");
  expect_error(with({used, scale, rate, text("POINT", "LABELS", {"Wrist", "Index", "Wrist"}),
                     analog_used, analog_rate}),
               "parameter POINT:LABELS", "duplicate label \"Wrist\"");
  expect_error(with({used, scale, rate, text("POINT", "LABELS", {"Wrist", "   ", "Thumb"}),
                     analog_used, analog_rate}),
               "parameter POINT:LABELS", "label 2 is empty");
  expect_error(with({used, scale, rate, labels, ints("ANALOG", "USED", {3}), analog_rate}),
               "parameter ANALOG:USED", "the header says 6 analog values per frame");
  expect_error(with({used, scale, rate, labels, analog_used, real("ANALOG", "RATE", 250)}),
               "parameter ANALOG:RATE", "not a whole multiple");
  expect_error(with({ints("POINT", "USED", {0}), scale, rate, labels, analog_used, analog_rate}),
               "byte 2", "no 3D points");
  expect_error(
      with({used, scale, rate, labels, analog_used, analog_rate, ints("POINT", "DATA_START", {1})}),
      "byte 16", "data section starts at block 1");
  expect_error(with({used, scale, rate, labels, analog_used, analog_rate,
                     ints("POINT", "DATA_START", {500})}),
               "frame 1", "truncated");
  expect_error(with({real("POINT", "USED", 2.5), scale, rate, labels, analog_used, analog_rate}),
               "parameter POINT:USED", "not a non-negative whole number");
  expect_error(with({used, scale, real("POINT", "RATE", 0), labels, analog_used}), "POINT:RATE",
               "rate is 0 Hz for 4 frames");
}

// ---- Irregular files other readers accept: read, with a warning --------------------------------

TEST_F(ReadC3dTest, DuplicateParameterKeepsTheFirst) {
  C3dSpec spec = default_spec();
  // POINT:RATE, POINT:USED and POINT:LABELS again, with other values, after the standard ones.
  spec.extra = {real("POINT", "RATE", 50), ints("POINT", "USED", {2}),
                text("POINT", "LABELS", {"A", "B", "C"})};
  const Bytes bytes = build_c3d(spec);
  const MarkerData data = read(bytes);
  EXPECT_EQ(data.rate_hz, 100.0);
  EXPECT_EQ(data.times_s, (std::vector<double>{0.0, 0.01, 0.02, 0.03}));
  EXPECT_EQ(data.labels, (std::vector<std::string>{"Wrist", "Index", "Thumb"}));
  EXPECT_EQ(data.at(3, 2), Eigen::Vector3d(32.125, -199.0, 999.25));
  EXPECT_TRUE(is_missing(data.at(2, 1)));

  const auto rate = record_offsets(bytes, "RATE");
  const auto used = record_offsets(bytes, "USED");
  const auto labels = record_offsets(bytes, "LABELS");
  ASSERT_EQ(rate.size(), 2u);
  ASSERT_EQ(used.size(), 2u);
  ASSERT_EQ(labels.size(), 2u);
  auto duplicate = [&](const std::string& name, const std::vector<std::size_t>& at) {
    return in_c3d() + "byte " + std::to_string(at[1]) + " (parameter POINT:" + name +
           "): duplicate parameter POINT:" + name + " ignored; the first, at byte " +
           std::to_string(at[0]) + ", is used";
  };
  EXPECT_EQ(data.warnings,
            (std::vector<std::string>{duplicate("RATE", rate), duplicate("USED", used),
                                      duplicate("LABELS", labels)}));
  // The same parameter name in another group is no duplicate.
  spec = default_spec();
  spec.extra = {real("FORCE_PLATFORM", "RATE", 1000)};
  EXPECT_TRUE(read(build_c3d(spec)).warnings.empty());
}

TEST_F(ReadC3dTest, ParameterSectionLongerThanItsBlockCount) {
  // 600 bytes of POINT:DESCRIPTIONS take the records into a second block, but the parameter
  // header says 1: the records are read to the last one, DESCRIPTIONS' data crossing byte 1024
  // included, and the data section found after them.
  C3dSpec spec = default_spec();
  spec.extra = {text("POINT", "DESCRIPTIONS",
                     {std::string(200, 'a'), std::string(200, 'b'), std::string(200, 'c')}),
                ints("POINT", "AFTER", {7})};
  const MarkerData reference = read(build_c3d(spec));
  ASSERT_EQ(reference.frame_count(), 4u);
  EXPECT_TRUE(reference.warnings.empty());
  for (int declared : {1, 0}) {
    SCOPED_TRACE(declared);
    spec.declared_parameter_blocks = declared;
    const Bytes bytes = build_c3d(spec);
    ASSERT_EQ(bytes[514], declared);
    const std::size_t end = records_end(bytes);
    ASSERT_GT(end, 1024u);
    const MarkerData data = read(bytes);
    expect_identical(reference, data);
    EXPECT_EQ(data.at(3, 2), Eigen::Vector3d(32.125, -199.0, 999.25));
    EXPECT_EQ(data.warnings,
              (std::vector<std::string>{
                  in_c3d() + "byte 514 (parameter header): the parameter records run to byte " +
                  std::to_string(end) + ", past the " + std::to_string(declared) +
                  " blocks (to byte " + std::to_string(512 + 512 * declared) +
                  ") the parameter header declares; read to the last record"}));
  }

  // A block count past the data section (and the file): the records end in time; read.
  spec = default_spec();
  spec.declared_parameter_blocks = 250;
  const Bytes bytes = build_c3d(spec);
  const MarkerData data = read(bytes);
  EXPECT_EQ(data.at(3, 2), Eigen::Vector3d(32.125, -199.0, 999.25));
  EXPECT_EQ(
      data.warnings,
      (std::vector<std::string>{in_c3d() +
                                "byte 514 (parameter header): the parameter header declares 250 "
                                "blocks (to byte 128512), past the start of the data section at "
                                "byte 1024; read to the last record, at byte " +
                                std::to_string(records_end(bytes))}));

  // Records running into the data section contradict the file: POINT:DATA_START = 2 puts the
  // data where the parameters are.
  spec = default_spec();
  spec.extra = {ints("POINT", "DATA_START", {2})};
  expect_error(build_c3d(spec), "byte 512 (parameter section)",
               "into the data section, which starts at byte 512");
  // A last record pointing on to the data section (offset word not 0) ends the records there,
  // whatever is in the data (0.1 starts with 0xcd: a record of 51 characters if read as one).
  spec = default_spec();
  spec.frames[0][0][0] = 0.1;
  Bytes on = build_c3d(spec);
  const Record last_record = records(on).back();
  const std::size_t offset_at = last_record.offset + 2 + last_record.name.size();
  put16(on, offset_at, std::uint16_t(1024 - offset_at), kIntel);
  const MarkerData pointing_on = read(on);
  EXPECT_EQ(pointing_on.at(0, 0).x(), double(0.1f));
  EXPECT_EQ(pointing_on.at(3, 2), Eigen::Vector3d(32.125, -199.0, 999.25));
  EXPECT_TRUE(pointing_on.warnings.empty()) << pointing_on.warnings.front();
  // Reading to the last record never reads past the file: a chain whose last record is cut.
  Bytes cut = build_c3d(default_spec());
  cut[514] = 0;
  const std::size_t last = records(cut).back().offset;
  cut.resize(last + 6);
  expect_error(cut, "byte " + std::to_string(last + 6), "file is truncated");
}

TEST_F(ReadC3dTest, HeaderDisagreeingWithParametersFollowsTheParameters) {
  C3dSpec spec = default_spec();
  spec.scale = -0.125;  // float storage: only the sign matters
  // TRIAL:ACTUAL_START_FIELD / END_FIELD say frames 7..10; the header says 1..4.
  spec.extra = {ints("TRIAL", "ACTUAL_START_FIELD", {7, 0}),
                ints("TRIAL", "ACTUAL_END_FIELD", {10, 0}), ints("POINT", "DATA_START", {3})};
  Bytes bytes = build_c3d(spec);
  put16(bytes, 2, 5, kIntel);          // points: 5 (POINT:USED 3)
  put_real(bytes, 12, -0.5f, kIntel);  // scale -0.5 (POINT:SCALE -0.125)
  put_real(bytes, 20, 50.0f, kIntel);  // rate 50 Hz (POINT:RATE 100)
  put16(bytes, 16, 9, kIntel);         // data start block 9 (POINT:DATA_START 3)
  const MarkerData data = read(bytes);
  EXPECT_EQ(data.marker_count(), 3u);
  EXPECT_EQ(data.rate_hz, 100.0);
  EXPECT_EQ(data.first_frame, 7);
  EXPECT_EQ(data.times_s, (std::vector<double>{0.0, 0.01, 0.02, 0.03}));
  EXPECT_EQ(data.at(0, 0), Eigen::Vector3d(0.125, -200.0, 1000.0));
  EXPECT_EQ(data.at(3, 2), Eigen::Vector3d(32.125, -199.0, 999.25));
  EXPECT_TRUE(is_missing(data.at(2, 1)));

  auto at = [&](const std::string& name, int group) {
    return "byte " + std::to_string(record_offsets(bytes, name, group).at(0));
  };
  EXPECT_EQ(data.warnings,
            (std::vector<std::string>{
                in_c3d() + at("USED", 1) +
                    " (parameter POINT:USED): POINT:USED is 3 but the header (byte 2) says 5; "
                    "the parameter is used",
                in_c3d() + at("SCALE", 1) +
                    " (parameter POINT:SCALE): POINT:SCALE is -0.125 but the header (byte 12) says "
                    "-0.5; the parameter is used",
                in_c3d() + at("RATE", 1) +
                    " (parameter POINT:RATE): POINT:RATE is 100 but the header (byte 20) says 50; "
                    "the parameter is used",
                in_c3d() + at("DATA_START", 1) +
                    " (parameter POINT:DATA_START): POINT:DATA_START is 3 but the header (byte 16) "
                    "says 9; the parameter is used",
                in_c3d() + at("ACTUAL_START_FIELD", 3) +
                    " (parameter TRIAL:ACTUAL_START_FIELD): TRIAL:ACTUAL_START_FIELD is 7 but the "
                    "header (byte 6) says 1; the parameter is used",
                in_c3d() + at("ACTUAL_END_FIELD", 3) +
                    " (parameter TRIAL:ACTUAL_END_FIELD): TRIAL:ACTUAL_END_FIELD is 10 but the "
                    "header (byte 8) says 4; the parameter is used"}));

  // A take longer than the header's 16 bits can say is no disagreement: frames 65541..65544.
  spec.extra = {ints("TRIAL", "ACTUAL_START_FIELD", {5, 1}),
                ints("TRIAL", "ACTUAL_END_FIELD", {8, 1})};
  const MarkerData longer = read(build_c3d(spec));
  EXPECT_EQ(longer.first_frame, 65541);
  EXPECT_EQ(longer.frame_count(), 4u);
  EXPECT_TRUE(longer.warnings.empty()) << longer.warnings.front();
}

TEST_F(ReadC3dTest, FollowingTheParametersIsBoundedByTheFile) {
  // POINT:USED (parameters win) claims more points than the file holds: an error from the file
  // size, whatever the header says; the same for frames from TRIAL:ACTUAL_END_FIELD.
  C3dSpec spec = default_spec();
  spec.standard_params = false;
  spec.analog_channels = 0;
  spec.extra = {real("POINT", "USED", 4e9), real("POINT", "SCALE", -1), real("POINT", "RATE", 100),
                text("POINT", "LABELS", {"a", "b", "c"})};
  expect_error(
      build_c3d(spec), "frame 1, byte 1024",
      "file is truncated: 4 frames (header bytes 6-9) of 64000000000 bytes (4000000000 "
      "points, 0 analog values) from byte 1024 need 256000001024 bytes, the file has 1216");

  spec = default_spec();
  spec.extra = {ints("TRIAL", "ACTUAL_START_FIELD", {1, 0}),
                ints("TRIAL", "ACTUAL_END_FIELD", {65535, 65535})};
  expect_error(build_c3d(spec), "frame 5, byte 1312",
               "file is truncated: 4294967295 frames (TRIAL:ACTUAL_START_FIELD..ACTUAL_END_FIELD)"
               " of 72 bytes (3 points, 6 analog values) from byte 1024 need 309237646264 bytes, "
               "the file has 1312");
}

// A crafted file claiming billions of frames or points is refused from the file's real size
// before anything is allocated: under a 1 GiB address-space limit the reader still ends in its
// InputError, not std::bad_alloc.
TEST_F(ReadC3dTest, HugeClaimedCountsAreRefusedUnderAnAddressSpaceLimit) {
  if (testing::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer needs the address space";
  ASSERT_TRUE(testing::address_limit_works()) << "2 GiB allocated under the limit";
  C3dSpec frames = default_spec();
  frames.extra = {ints("TRIAL", "ACTUAL_START_FIELD", {1, 0}),
                  ints("TRIAL", "ACTUAL_END_FIELD", {65535, 65535})};
  C3dSpec points = default_spec();
  points.standard_params = false;
  points.analog_channels = 0;
  points.extra = {real("POINT", "USED", 4e9), real("POINT", "SCALE", -1),
                  real("POINT", "RATE", 100), text("POINT", "LABELS", {"a", "b", "c"})};
  for (const C3dSpec& spec : {frames, points}) {
    const fs::path path = save(build_c3d(spec));
    const testing::LimitedRun run = testing::run_with_address_limit([&] { read_c3d(path); });
    EXPECT_EQ(run.outcome, testing::LimitedRun::Outcome::kInputError) << run.message;
    EXPECT_NE(run.message.find(path.string() + ":frame "), std::string::npos) << run.message;
    EXPECT_NE(run.message.find("file is truncated"), std::string::npos) << run.message;
  }
  // An ordinary file reads under the same limit.
  const fs::path good = save(build_c3d(default_spec()));
  EXPECT_EQ(testing::run_with_address_limit([&] { read_c3d(good); }).outcome,
            testing::LimitedRun::Outcome::kReturned);
}

TEST_F(ReadC3dTest, BinaryGarbageNeverCrashes) {
  std::mt19937 random(2024);
  Bytes garbage(4096);
  for (auto& b : garbage) b = std::uint8_t(random());
  garbage[1] = 0x50;
  garbage[0] = 2;
  EXPECT_THROW(read(garbage), InputError);
  // Random mutations of real and synthetic files: each reads or throws InputError.
  const std::vector<Bytes> seeds = {testing::test_data_bytes("c3d/MyCube.c3d"),
                                    build_c3d(default_spec())};
  int errors = 0;
  for (int trial = 0; trial < 1200; ++trial) {
    Bytes bytes = seeds[trial % 2];
    const int edits = 1 + trial % 5;
    for (int e = 0; e < edits; ++e) {
      // Bias towards the header and parameter section, where the structure lives.
      const std::size_t at =
          random() % std::min<std::size_t>(bytes.size(), trial % 3 ? 1536 : 1u << 20);
      bytes[at] = std::uint8_t(random());
    }
    if (trial % 7 == 0) bytes.resize(random() % bytes.size());
    try {
      read(bytes);
    } catch (const InputError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 100) << "mutations should mostly be detected";
}

}  // namespace
}  // namespace glovebake
