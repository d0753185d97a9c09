// ROS 2 bags: MCAP (zstd, lz4, none; with and without a summary), rosbag2's SQLite storage, the
// real CDR fixture inside a bag, bit-identical runs against the FoMo folder, and broken bags.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>

#include "pipeline.hpp"
#include "test_helpers.hpp"
#include "tiro/io/cdr_bscan.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/fomo_session.hpp"
#include "tiro/io/mcap.hpp"
#include "tiro/io/open_sequence.hpp"
#include "tiro/io/polar_png.hpp"
#include "tiro/io/ros2_messages.hpp"
#include "tiro/io/rosbag.hpp"
#include "tiro/sim/sim_config.hpp"
#include "tiro/sim/simulator.hpp"

using namespace tiro;
namespace fs = std::filesystem;

namespace {

sim::Simulator short_sim(double seconds, std::uint64_t seed = 4) {
  auto cfg = sim::make_simulator_config("red", "summer", seed, "");
  cfg.max_duration_s = seconds;
  return sim::Simulator(cfg);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

std::vector<std::uint8_t> bytes_of(const fs::path& p) {
  const auto s = slurp(p);
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), b.size());
}

std::string trajectory_of(const io::SequenceSource& src, const fs::path& out) {
  cli::RunOptions opt;
  opt.progress = opt.print_config = false;
  const auto s = cli::run_pipeline(src, opt, out.string());
  EXPECT_TRUE(s.error.empty()) << s.error;
  return slurp(out / "trajectory.tum");
}

/// A one-message bag: `payload` on /radar/b_scan_msg plus a /tf_static with base_link -> navtech.
void write_single_scan_bag(const fs::path& path, const std::vector<std::uint8_t>& payload) {
  io::McapWriter w(path.string(), io::McapWriter::Compression::kZstd);
  const auto tf = w.add_channel(
      "/tf_static", w.add_schema(io::kTfMsgName, "ros2msg", io::tf_msg_definition()), "cdr");
  const auto radar =
      w.add_channel("/radar/b_scan_msg",
                    w.add_schema(io::kBScanMsgName, "ros2msg", io::bscan_msg_definition()), "cdr");
  w.write(tf, 1, 1,
          io::encode_tf_message_cdr({{"base_link", "navtech", Eigen::Isometry3d::Identity()}}, 0));
  w.write(radar, 2, 2, payload);
  w.close();
}

}  // namespace

TEST(Rosbag, RealCdrFixtureInABagDecodesToTheFixtureScan) {
  TIRO_NEED_FIXTURE("fomo/cdr/radar_bscan.cdr");
  const auto payload = bytes_of(test::fixture("fomo/cdr/radar_bscan.cdr"));
  const auto dir = test::temp_dir("bag_fixture");
  write_single_scan_bag(dir / "one.mcap", payload);
  const io::RosbagSource bag((dir / "one.mcap").string());
  ASSERT_EQ(bag.num_scans(), 1u);
  EXPECT_FALSE(bag.has_imu());
  const auto direct = io::decode_bscan_cdr(payload, "fixture");
  EXPECT_EQ(direct.scan.num_azimuths(), 400u);
  test::expect_same_scan(bag.scan(0), direct.scan);
}

TEST(Rosbag, EncodedScanSurvivesTheBagBitForBit) {
  const auto sim = short_sim(2);
  // As the FoMo reader gives it (azimuths from the encoder, as every reader computes them).
  const PolarScan scan =
      io::polar_scan_from_image(io::polar_scan_to_image(sim.scan(3)), io::fomo_layout(), "sim");
  const auto dir = test::temp_dir("bag_encode");
  write_single_scan_bag(dir / "one.mcap", io::encode_bscan_cdr(scan, "navtech"));
  test::expect_same_scan(io::RosbagSource((dir / "one.mcap").string()).scan(0), scan);
}

TEST(Rosbag, SimulatedSessionStreamedAsFolderAndAsMcapGivesBitIdenticalTrajectories) {
  const auto sim = short_sim(14);
  const auto dir = test::temp_dir("bag_identical");
  sim.write_session((dir / "folder").string());
  const std::string folder = trajectory_of(io::FomoSource((dir / "folder").string()), dir / "r0");
  ASSERT_GT(std::count(folder.begin(), folder.end(), '\n'), 50);
  // Streamed from the simulator (`tiro run --sim`): the same numbers as its files.
  EXPECT_EQ(trajectory_of(sim, dir / "r_stream"), folder);
  // One bag at a time, removed once read: uncompressed, 14 s of scans are 145 MB, and CI
  // machines have been seen with little disk.
  const std::pair<const char*, io::McapWriter::Compression> bags[] = {
      {"zstd.mcap", io::McapWriter::Compression::kZstd},
      {"lz4.mcap", io::McapWriter::Compression::kLz4},
      {"none.mcap", io::McapWriter::Compression::kNone}};
  for (const auto& [name, compression] : bags) {
    const auto bag = dir / name;
    io::write_mcap_session(sim, bag.string(), compression);
    {
      const io::RosbagSource src(bag.string());
      EXPECT_EQ(src.num_scans(), sim.num_scans()) << name;
      EXPECT_EQ(src.imu().size(), sim.imu().size()) << name;
      EXPECT_EQ(trajectory_of(src, dir / (std::string("r_") + name)), folder) << name;
    }
    if (compression == io::McapWriter::Compression::kZstd) {
      // Ground truth rides beside the bag, so the CLI scores a bag like a folder.
      const auto r =
          test::run_tiro("run " + bag.string() + " --quiet --out " + (dir / "cli").string());
      ASSERT_EQ(r.exit_code, 0) << r.output;
      EXPECT_TRUE(test::read_json(dir / "cli" / "summary.json").contains("ape_rmse_m"));
      EXPECT_EQ(slurp(dir / "cli" / "trajectory.tum"), folder);
    }
    std::filesystem::remove(bag);
  }
}

TEST(Rosbag, SummaryAndLinearScanFindTheSameMessages) {
  const auto sim = short_sim(3);
  const auto dir = test::temp_dir("bag_summary");
  io::write_mcap_session(sim, (dir / "full.mcap").string());
  auto b = bytes_of(dir / "full.mcap");
  // Footer: opcode, length, summary_start, summary_offset_start, crc, then the 8-byte magic.
  const std::size_t summary_start_at = b.size() - 8 - 20;
  std::fill(b.begin() + summary_start_at, b.begin() + summary_start_at + 8, 0);
  write_bytes(dir / "nosummary.mcap", b);
  const io::RosbagSource with((dir / "full.mcap").string()),
      without((dir / "nosummary.mcap").string());
  ASSERT_EQ(with.num_scans(), without.num_scans());
  EXPECT_EQ(with.imu().size(), without.imu().size());
  test::expect_same_scan(with.scan(with.num_scans() - 1), without.scan(without.num_scans() - 1));
  EXPECT_TRUE(with.calibration()
                  .lookup("base_link", "navtech")
                  .isApprox(sim.calibration().lookup("base_link", "navtech")));
}

TEST(Rosbag, Db3AndRosbagFolderReadLikeTheMcap) {
  const auto sim = short_sim(3);
  const auto dir = test::temp_dir("bag_db3");
  io::write_mcap_session(sim, (dir / "s.mcap").string());
  // Copy every message into rosbag2's SQLite schema, the way `ros2 bag convert` would.
  fs::create_directories(dir / "bag");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "bag" / "bag_0.db3").c_str(), &db), SQLITE_OK);
  sqlite3_exec(db,
               "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, "
               "serialization_format TEXT, offered_qos_profiles TEXT);"
               "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp "
               "INTEGER, data BLOB);",
               nullptr, nullptr, nullptr);
  io::McapReader mcap((dir / "s.mcap").string());
  for (const auto& [id, c] : mcap.channels()) {
    const std::string sql = "INSERT INTO topics VALUES(" + std::to_string(id + 1) + ",'" + c.topic +
                            "','" + c.schema_name + "','cdr','')";
    sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  }
  sqlite3_stmt* ins = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?,?,?)", -1, &ins,
                     nullptr);
  sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr);
  mcap.for_each_message(
      [&](const io::McapReader::MessageRef& ref, const std::uint8_t* data, std::size_t size) {
        sqlite3_bind_int(ins, 1, ref.channel + 1);
        sqlite3_bind_int64(ins, 2, static_cast<sqlite3_int64>(ref.log_time_ns));
        sqlite3_bind_blob(ins, 3, data, static_cast<int>(size), SQLITE_TRANSIENT);
        sqlite3_step(ins);
        sqlite3_reset(ins);
      });
  sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_finalize(ins);
  sqlite3_close(db);
  std::ofstream(dir / "bag" / "metadata.yaml")
      << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
         "  relative_file_paths:\n    - bag_0.db3\n";

  EXPECT_EQ(io::detect_sequence_format((dir / "bag").string()), io::SequenceFormat::kRosbag);
  const io::RosbagSource from_mcap((dir / "s.mcap").string()),
      from_db3((dir / "bag" / "bag_0.db3").string()), from_folder((dir / "bag").string());
  for (const auto* src : {&from_db3, &from_folder}) {
    ASSERT_EQ(src->num_scans(), from_mcap.num_scans());
    ASSERT_EQ(src->imu().size(), from_mcap.imu().size());
    EXPECT_EQ(src->imu().back().gyro_rad_s, from_mcap.imu().back().gyro_rad_s);
    test::expect_same_scan(src->scan(5), from_mcap.scan(5));
  }
  EXPECT_EQ(from_folder.name(), "bag");

  std::ofstream(dir / "junk.db3") << "this is not an SQLite database, just text\n";
  EXPECT_NE(test::error_of<io::InputError>([&] {
              io::RosbagSource((dir / "junk.db3").string());
            }).find("junk.db3: not a rosbag2 SQLite bag"),
            std::string::npos);
  std::ofstream(dir / "bag" / "metadata.yaml")
      << "rosbag2_bagfile_information:\n  relative_file_paths:\n    - bag_1.db3\n";
  EXPECT_NE(test::error_of<io::InputError>([&] {
              io::RosbagSource((dir / "bag").string());
            }).find("lists bag_1.db3, which is missing"),
            std::string::npos);
}

TEST(Rosbag, TruncatedAndCorruptBagsGiveClearErrors) {
  const auto sim = short_sim(3);
  const auto dir = test::temp_dir("bag_broken");
  io::write_mcap_session(sim, (dir / "ok.mcap").string(), io::McapWriter::Compression::kNone);
  const auto good = bytes_of(dir / "ok.mcap");

  write_bytes(dir / "half.mcap", {good.begin(), good.begin() + good.size() / 2});
  const std::string half =
      test::error_of<io::InputError>([&] { io::RosbagSource((dir / "half.mcap").string()); });
  EXPECT_NE(half.find("half.mcap: MCAP: record at byte"), std::string::npos) << half;
  EXPECT_NE(half.find("truncated"), std::string::npos) << half;

  auto bad_magic = good;
  bad_magic[1] = 'X';
  write_bytes(dir / "magic.mcap", bad_magic);
  EXPECT_NE(test::error_of<io::InputError>([&] {
              io::RosbagSource((dir / "magic.mcap").string());
            }).find("not an MCAP file (bad magic)"),
            std::string::npos);

  // A flipped byte in the middle of an uncompressed chunk: only its CRC can tell.
  auto flipped = good;
  flipped[good.size() / 2] ^= 0x5a;
  write_bytes(dir / "flipped.mcap", flipped);
  const std::string crc =
      test::error_of<io::InputError>([&] { io::RosbagSource((dir / "flipped.mcap").string()); });
  EXPECT_NE(crc.find("CRC-32 of the records does not match"), std::string::npos) << crc;

  // The same flip under zstd breaks the compressed stream or its CRC.
  io::write_mcap_session(sim, (dir / "z.mcap").string(), io::McapWriter::Compression::kZstd);
  auto z = bytes_of(dir / "z.mcap");
  z[z.size() / 2] ^= 0x5a;
  write_bytes(dir / "zflip.mcap", z);
  const std::string zerr =
      test::error_of<io::InputError>([&] { io::RosbagSource((dir / "zflip.mcap").string()); });
  EXPECT_TRUE(zerr.find("zstd") != std::string::npos || zerr.find("CRC-32") != std::string::npos)
      << zerr;

  // A bag without the radar names the topics it has; a topic of the wrong type is refused.
  {
    io::McapWriter w((dir / "imu_only.mcap").string());
    const auto ch =
        w.add_channel("/vn100/data_raw",
                      w.add_schema(io::kImuMsgName, "ros2msg", io::imu_msg_definition()), "cdr");
    w.write(ch, 1, 1, io::encode_imu_cdr(sim.imu()[0], "vectornav"));
    w.close();
  }
  const std::string none =
      test::error_of<io::InputError>([&] { io::RosbagSource((dir / "imu_only.mcap").string()); });
  EXPECT_NE(none.find("the bag has: /vn100/data_raw (sensor_msgs/msg/Imu)"), std::string::npos)
      << none;
  io::BagTopics wrong;
  wrong.radar = "/vn100/data_raw";
  EXPECT_NE(test::error_of<io::InputError>(
                [&] { io::RosbagSource((dir / "imu_only.mcap").string(), wrong); })
                .find("topic /vn100/data_raw carries sensor_msgs/msg/Imu, expected "
                      "navtech_msgs/msg/RadarBScanMsg"),
            std::string::npos);

  // The CLI: exit code 2 and the file named, nothing thrown past main.
  const auto r = test::run_tiro("run " + (dir / "half.mcap").string() + " --quiet --out " +
                                (dir / "run").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("half.mcap"), std::string::npos) << r.output;
}

TEST(Rosbag, MissingExtrinsicsAskForCalibAndCalibReplacesTfStatic) {
  const auto sim = short_sim(2);
  const auto dir = test::temp_dir("bag_calib");
  {
    io::McapWriter w((dir / "notf.mcap").string());
    const auto ch = w.add_channel(
        "/radar/b_scan_msg", w.add_schema(io::kBScanMsgName, "ros2msg", io::bscan_msg_definition()),
        "cdr");
    w.write(ch, 1, 1, io::encode_bscan_cdr(sim.scan(0), "radar_link"));
    w.close();
  }
  EXPECT_NE(test::error_of<io::InputError>([&] {
              io::RosbagSource((dir / "notf.mcap").string());
            }).find("no /tf_static in the bag for the extrinsics: pass --calib"),
            std::string::npos);
  io::write_transforms_json((dir / "t.json").string(),
                            io::FrameTree({{"base_link", "radar_link",
                                            sim.calibration().lookup("base_link", "navtech")}}));
  const io::RosbagSource src((dir / "notf.mcap").string(), {}, (dir / "t.json").string());
  // The message's frame (radar_link) is joined to FoMo's name, so the lookup works.
  EXPECT_TRUE(src.calibration()
                  .lookup("base_link", "navtech")
                  .isApprox(sim.calibration().lookup("base_link", "navtech")));
}

TEST(Rosbag, EveryTruncationOfAMessageIsAnInputError) {
  // Each prefix of valid payloads: a reader must say "truncated", never allocate what a cut
  // length field claims, never read past the end (fuzzing found a sequence whose alignment had
  // already passed the end of the buffer: a read out of bounds, which the sanitizer build catches).
  PolarScan scan;
  scan.num_bins = 3;
  for (int a = 0; a < 5; ++a) {
    scan.azimuth_t_us.push_back(1000 + a);
    scan.encoder.push_back(std::uint16_t(a * 14));
  }
  scan.intensity.assign(15, 7);
  ImuSample imu;
  imu.t_us = 5;
  const auto bscan = io::encode_bscan_cdr(scan, "navtech");
  const auto imu_msg = io::encode_imu_cdr(imu, "vectornav");
  const auto tf = io::encode_tf_message_cdr({{"a", "b", Eigen::Isometry3d::Identity()}}, 0);
  EXPECT_EQ(io::decode_bscan_cdr(bscan, "full").scan.num_azimuths(), 5u);
  for (std::size_t n = 0; n < bscan.size(); ++n)
    EXPECT_THROW(io::decode_bscan_cdr({bscan.begin(), bscan.begin() + n}, "cut"), io::InputError)
        << n;
  for (std::size_t n = 0; n < imu_msg.size(); ++n)
    EXPECT_THROW(io::decode_imu_cdr(imu_msg.data(), n, "cut"), io::InputError) << n;
  for (std::size_t n = 0; n < tf.size(); ++n)
    EXPECT_THROW(io::decode_tf_message_cdr(tf.data(), n, "cut"), io::InputError) << n;
}
