// Bad input is rejected with a typed error naming the file (and the line for text files).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_helpers.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/fomo_session.hpp"
#include "tiro/io/imu_csv.hpp"
#include "tiro/io/polar_png.hpp"
#include "tiro/io/trajectory_io.hpp"

using namespace tiro;
namespace fs = std::filesystem;

namespace {

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

// Expects InputError whose message contains every fragment.
template <typename F>
void expect_input_error(F&& f, const std::vector<std::string>& fragments) {
  try {
    f();
    FAIL() << "no error thrown";
  } catch (const io::InputError& e) {
    for (const auto& frag : fragments)
      EXPECT_NE(std::string(e.what()).find(frag), std::string::npos)
          << "message: " << e.what() << "\nmissing: " << frag;
  }
}

PolarScan small_scan(int rows = 8, int bins = 20) {
  PolarScan s;
  s.num_bins = bins;
  for (int a = 0; a < rows; ++a) {
    s.azimuth_t_us.push_back(1000 + 625 * a);
    s.encoder.push_back(static_cast<std::uint16_t>(14 * a));
    s.azimuth_rad.push_back(0);
    s.row_flag.push_back(0);
  }
  s.t_us = 1000;
  s.intensity.assign(rows * bins, 7);
  return s;
}

std::vector<std::uint8_t> scan_png(const PolarScan& s) {
  return io::encode_png_gray8(io::polar_scan_to_image(s));
}

}  // namespace

TEST(BadInput, TruncatedPng) {
  const auto dir = test::temp_dir("trunc");
  auto bytes = scan_png(small_scan());
  bytes.resize(bytes.size() / 2);
  const auto p = (dir / "1000.png").string();
  io::write_file_bytes(p, bytes);
  expect_input_error([&] { io::read_polar_png(p, io::fomo_layout()); }, {p, "truncated PNG"});
}

TEST(BadInput, CorruptPngData) {
  const auto dir = test::temp_dir("corrupt");
  auto bytes = scan_png(small_scan());
  bytes[bytes.size() / 2] ^= 0xFF;
  const auto p = (dir / "1000.png").string();
  io::write_file_bytes(p, bytes);
  expect_input_error([&] { io::read_polar_png(p, io::fomo_layout()); }, {p, "CRC mismatch"});
}

TEST(BadInput, NotAPng) {
  const auto dir = test::temp_dir("notpng");
  const auto p = (dir / "1000.png").string();
  write_text(p, "hello");
  expect_input_error([&] { io::read_polar_png(p, io::fomo_layout()); }, {p, "bad signature"});
}

TEST(BadInput, WrongWidth) {
  const auto dir = test::temp_dir("width");
  const auto p = (dir / "1000.png").string();
  io::write_file_bytes(p, scan_png(small_scan(8, 20)));
  io::PolarLayout layout = io::fomo_layout();
  layout.expected_bins = 6848;
  expect_input_error([&] { io::read_polar_png(p, layout); }, {p, "width 31", "expected 6848"});
  // Within a session, every scan must have the first scan's width.
  fs::create_directories(dir / "s" / "navtech");
  io::write_file_bytes((dir / "s/navtech/1000.png").string(), scan_png(small_scan(8, 20)));
  auto other = small_scan(8, 30);
  other.t_us = 5000;
  io::write_file_bytes((dir / "s/navtech/5000.png").string(), scan_png(other));
  io::FomoSessionReader session((dir / "s").string());
  EXPECT_NO_THROW(session.read_scan(0));
  expect_input_error([&] { session.read_scan(1); }, {"5000.png", "expected 20"});
}

TEST(BadInput, UnsortedAndDuplicateAzimuthTimestamps) {
  const auto dir = test::temp_dir("rowtime");
  auto s = small_scan();
  s.azimuth_t_us[3] = s.azimuth_t_us[2];
  const auto p = (dir / "1000.png").string();
  io::write_file_bytes(p, scan_png(s));
  expect_input_error([&] { io::read_polar_png(p, io::fomo_layout()); }, {p, "row 3", "duplicate"});
}

TEST(BadInput, EncoderOutOfRange) {
  const auto dir = test::temp_dir("enc");
  auto s = small_scan();
  s.encoder[2] = 6000;
  const auto p = (dir / "1000.png").string();
  io::write_file_bytes(p, scan_png(s));
  expect_input_error([&] { io::read_polar_png(p, io::fomo_layout()); }, {p, "row 2", "encoder"});
}

TEST(BadInput, ImuCsvCases) {
  const auto dir = test::temp_dir("imu");
  const auto p = (dir / "vectornav.csv").string();
  const std::string head = "t,ax,ay,az,lx,ly,lz\n1000,0,0,0,0,0,9.8\n";
  write_text(p, head + "2000,0,0,0,0,9.8\n");
  expect_input_error([&] { io::read_imu_csv(p); },
                     {"vectornav.csv line 3", "expected 7 columns, found 6"});
  write_text(p, head + "2000,0,abc,0,0,0,9.8\n");
  expect_input_error([&] { io::read_imu_csv(p); },
                     {"vectornav.csv line 3", "column 3", "not a number"});
  write_text(p, head + "2000,0,0,nan,0,0,9.8\n");
  expect_input_error([&] { io::read_imu_csv(p); }, {"vectornav.csv line 3", "NaN"});
  write_text(p, head + "1000,0,0,0,0,0,9.8\n");
  expect_input_error([&] { io::read_imu_csv(p); }, {"vectornav.csv line 3", "duplicate timestamp"});
  write_text(p, head + "500,0,0,0,0,0,9.8\n");
  expect_input_error([&] { io::read_imu_csv(p); }, {"vectornav.csv line 3", "unsorted"});
  expect_input_error([&] { io::read_imu_csv((dir / "missing.csv").string()); },
                     {"missing.csv", "cannot open"});
}

TEST(BadInput, TrajectoryFiles) {
  const auto dir = test::temp_dir("traj");
  const auto p = (dir / "gt.txt").string();
  write_text(p, "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 1\n");
  expect_input_error([&] { io::read_trajectory(p, io::TrajectoryFormat::kTum); },
                     {"gt.txt line 2", "expected 8"});
  write_text(p, "2.0 0 0 0 0 0 0 1\n1.0 1 0 0 0 0 0 1\n");
  expect_input_error([&] { io::read_trajectory(p, io::TrajectoryFormat::kTum); },
                     {"gt.txt line 2", "unsorted"});
  write_text(p, "");
  expect_input_error([&] { io::read_trajectory(p, io::TrajectoryFormat::kTum); },
                     {"gt.txt", "no poses"});
}

TEST(BadInput, MissingSessionFolderAndRadarFolder) {
  const auto dir = test::temp_dir("missing");
  expect_input_error([&] { io::FomoSessionReader((dir / "nope").string()); },
                     {"nope", "does not exist"});
  expect_input_error([&] { io::FomoSessionReader(dir.string()); },
                     {"navtech", "missing radar folder"});
  fs::create_directories(dir / "navtech");
  io::write_file_bytes((dir / "navtech/abc.png").string(), scan_png(small_scan()));
  expect_input_error([&] { io::FomoSessionReader(dir.string()); },
                     {"abc.png", "not a microsecond timestamp"});
  fs::remove(dir / "navtech/abc.png");
  io::write_file_bytes((dir / "navtech/1000.png").string(), scan_png(small_scan()));
  io::FomoSessionReader session(dir.string());
  expect_input_error([&] { session.read_imu(); }, {"vectornav.csv", "missing IMU file"});
}

TEST(BadInput, CliExitsNonZeroWithMessage) {
  const auto dir = test::temp_dir("cli");
  write_text(dir / "gt.txt", "1.0 0 0 0 0 0 0 1\n2.0 nan 0 0 0 0 0 1\n");
  const auto r = test::run_tiro("eval --gt " + (dir / "gt.txt").string() + " --est " +
                                (dir / "gt.txt").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("gt.txt line 2"), std::string::npos) << r.output;
  const auto r2 = test::run_tiro("eval --gt " + (dir / "absent.txt").string() + " --est x");
  EXPECT_NE(r2.exit_code, 0);
  EXPECT_NE(r2.output.find("absent.txt"), std::string::npos) << r2.output;
}
