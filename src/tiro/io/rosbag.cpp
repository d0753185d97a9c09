#include "tiro/io/rosbag.hpp"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>

#include "tiro/io/cdr_bscan.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/ros2_messages.hpp"
#include "tiro/io/trajectory_io.hpp"

namespace fs = std::filesystem;

namespace tiro::io {

/// A topic as the bag declares it.
struct BagTopic {
  std::string name, type, encoding;
};
using BagVisitor = std::function<void(const std::string& topic, const McapReader::MessageRef&,
                                      std::int64_t row_id, const std::uint8_t*, std::size_t)>;

class RosbagSource::File {
 public:
  virtual ~File() = default;
  virtual const std::string& path() const = 0;
  virtual std::vector<BagTopic> topics() const = 0;
  /// Every message of `wanted` topics, in storage order.
  virtual void for_each(const std::vector<std::string>& wanted, const BagVisitor& visit) = 0;
  virtual std::vector<std::uint8_t> read(const McapReader::MessageRef& ref,
                                         std::int64_t row_id) const = 0;
};

namespace {

class McapFile : public RosbagSource::File {
 public:
  explicit McapFile(const std::string& path) : reader_(path) {}
  const std::string& path() const override { return reader_.path(); }
  std::vector<BagTopic> topics() const override {
    std::vector<BagTopic> out;
    for (const auto& [id, c] : reader_.channels())
      out.push_back({c.topic, c.schema_name, c.message_encoding});
    return out;
  }
  void for_each(const std::vector<std::string>& wanted, const BagVisitor& visit) override {
    std::map<std::uint16_t, std::string> ids;
    for (const auto& [id, c] : reader_.channels())
      if (std::find(wanted.begin(), wanted.end(), c.topic) != wanted.end()) ids[id] = c.topic;
    if (ids.empty()) return;
    reader_.for_each_message(
        [&](const McapReader::MessageRef& ref, const std::uint8_t* data, std::size_t size) {
          const auto it = ids.find(ref.channel);
          if (it != ids.end()) visit(it->second, ref, 0, data, size);
        });
  }
  std::vector<std::uint8_t> read(const McapReader::MessageRef& ref, std::int64_t) const override {
    return reader_.read(ref);
  }

 private:
  McapReader reader_;
};

/// rosbag2's SQLite storage: tables topics(id, name, type, serialization_format) and
/// messages(id, topic_id, timestamp, data).
class Db3File : public RosbagSource::File {
 public:
  explicit Db3File(const std::string& path) : path_(path) {
    if (!fs::is_regular_file(path)) throw InputError(path, "missing bag file");
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_FULLMUTEX,
                        nullptr) != SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : "cannot open";
      sqlite3_close(db_);
      throw InputError(path, "not a readable rosbag2 SQLite file: " + msg);
    }
    try {
      query("SELECT id, name, type, serialization_format FROM topics", [&](sqlite3_stmt* s) {
        topics_[sqlite3_column_int64(s, 0)] = {text(s, 1), text(s, 2), text(s, 3)};
      });
    } catch (...) {
      sqlite3_close(db_);
      throw;
    }
  }
  ~Db3File() override { sqlite3_close(db_); }
  const std::string& path() const override { return path_; }
  std::vector<BagTopic> topics() const override {
    std::vector<BagTopic> out;
    for (const auto& [id, t] : topics_) out.push_back(t);
    return out;
  }
  void for_each(const std::vector<std::string>& wanted, const BagVisitor& visit) override {
    for (const auto& entry : topics_) {
      const std::int64_t id = entry.first;
      const BagTopic& t = entry.second;  // a plain reference: lambdas cannot capture bindings
      if (std::find(wanted.begin(), wanted.end(), t.name) == wanted.end()) continue;
      // Radar payloads are megabytes: only their ids are listed here, read() fetches them.
      const bool radar = t.type == kBScanMsgName;
      const std::string sql = std::string("SELECT id, timestamp") + (radar ? "" : ", data") +
                              " FROM messages WHERE topic_id = " + std::to_string(id) +
                              " ORDER BY timestamp, id";
      query(sql, [&](sqlite3_stmt* s) {
        McapReader::MessageRef ref;
        ref.log_time_ns = static_cast<std::uint64_t>(sqlite3_column_int64(s, 1));
        const auto* data =
            radar ? nullptr : static_cast<const std::uint8_t*>(sqlite3_column_blob(s, 2));
        const std::size_t size = radar ? 0 : static_cast<std::size_t>(sqlite3_column_bytes(s, 2));
        visit(t.name, ref, sqlite3_column_int64(s, 0), data, size);
      });
    }
  }
  std::vector<std::uint8_t> read(const McapReader::MessageRef&,
                                 std::int64_t row_id) const override {
    std::vector<std::uint8_t> out;
    bool found = false;
    query("SELECT data FROM messages WHERE id = " + std::to_string(row_id), [&](sqlite3_stmt* s) {
      const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(s, 0));
      out.assign(p, p + sqlite3_column_bytes(s, 0));
      found = true;
    });
    if (!found) throw InputError(path_, "message " + std::to_string(row_id) + " is gone");
    return out;
  }

 private:
  static std::string text(sqlite3_stmt* s, int col) {
    const auto* p = sqlite3_column_text(s, col);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  void query(const std::string& sql, const std::function<void(sqlite3_stmt*)>& row) const {
    std::lock_guard<std::mutex> lock(mutex_);
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK)
      throw InputError(path_, std::string("not a rosbag2 SQLite bag: ") + sqlite3_errmsg(db_));
    int rc = 0;
    while ((rc = sqlite3_step(stmt)) == SQLITE_ROW) row(stmt);
    const std::string msg = sqlite3_errmsg(db_);
    sqlite3_finalize(stmt);
    if (rc != SQLITE_DONE) throw InputError(path_, "SQLite: " + msg + " (corrupt bag?)");
  }
  std::string path_;
  sqlite3* db_ = nullptr;
  std::map<std::int64_t, BagTopic> topics_;
  mutable std::mutex mutex_;
};

std::unique_ptr<RosbagSource::File> open_bag_file(const fs::path& p) {
  if (p.extension() == ".mcap") return std::make_unique<McapFile>(p.string());
  if (p.extension() == ".db3") return std::make_unique<Db3File>(p.string());
  throw InputError(p.string(), "not a ROS 2 bag file (.mcap or .db3)");
}

/// The storage files of a bag path, in order.
std::vector<fs::path> bag_files(const std::string& path) {
  const fs::path p(path);
  if (!fs::exists(p)) throw InputError(path, "bag does not exist");
  if (!fs::is_directory(p)) return {p};
  std::vector<fs::path> files;
  const fs::path meta = p / "metadata.yaml";
  if (fs::exists(meta)) {
    YAML::Node list;
    try {
      list = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"]["relative_file_paths"];
    } catch (const YAML::Exception& e) {
      throw InputError(meta.string(), std::string("not valid YAML: ") + e.what());
    }
    if (!list || !list.IsSequence())
      throw InputError(meta.string(), "no rosbag2_bagfile_information.relative_file_paths list");
    for (const auto& f : list) {
      const fs::path file = p / f.as<std::string>();
      if (!fs::exists(file))
        throw InputError(meta.string(), "lists " + f.as<std::string>() + ", which is missing");
      files.push_back(file);
    }
  } else {
    for (const auto& e : fs::directory_iterator(p))
      if (e.is_regular_file() &&
          (e.path().extension() == ".mcap" || e.path().extension() == ".db3"))
        files.push_back(e.path());
    std::sort(files.begin(), files.end());
  }
  if (files.empty()) throw InputError(path, "bag folder holds no .mcap or .db3 file");
  return files;
}

std::string join_topics(const std::vector<BagTopic>& topics) {
  std::string s;
  for (const auto& t : topics) s += (s.empty() ? "" : ", ") + t.name + " (" + t.type + ")";
  return s.empty() ? "none" : s;
}

}  // namespace

RosbagSource::RosbagSource(const std::string& path, const BagTopics& topics,
                           const std::string& calib_path)
    : path_(path), calib_path_(calib_path) {
  for (const auto& f : bag_files(path)) files_.push_back(open_bag_file(f));
  std::vector<BagTopic> all;
  for (const auto& f : files_)
    for (const auto& t : f->topics())
      if (std::none_of(all.begin(), all.end(), [&](const BagTopic& a) { return a.name == t.name; }))
        all.push_back(t);
  const auto find = [&](const std::string& name) -> const BagTopic* {
    for (const auto& t : all)
      if (t.name == name) return &t;
    return nullptr;
  };
  const auto pick = [&](const std::string& given, const std::vector<std::string>& fomo,
                        const char* type, bool required) -> std::string {
    std::vector<std::string> candidates = given.empty() ? fomo : std::vector<std::string>{given};
    for (const auto& c : candidates) {
      const BagTopic* t = find(c);
      if (!t) continue;
      if (t->type != type)
        throw InputError(path, "topic " + c + " carries " + t->type + ", expected " + type);
      if (t->encoding != "cdr")
        throw InputError(path, "topic " + c + " is encoded as '" + t->encoding + "', expected cdr");
      return c;
    }
    if (required)
      throw InputError(path, std::string("no ") + type + " topic " +
                                 (given.empty() ? "among FoMo's names" : given) +
                                 " (pass --radar-topic); the bag has: " + join_topics(all));
    return "";
  };
  radar_topic_ =
      pick(topics.radar, {"/radar/b_scan_msg", "/navtech/b_scan_msg"}, kBScanMsgName, true);
  imu_topic_ = pick(topics.imu, {"/vn100/data_raw", "/vectornav/data_raw", "/imu/data"},
                    kImuMsgName, !topics.imu.empty());
  const bool has_tf = find("/tf_static") && find("/tf_static")->type == kTfMsgName;

  struct Stamped {
    std::uint64_t log_time_ns;
    ScanRef ref;
  };
  std::vector<Stamped> radar;
  std::vector<std::string> wanted{radar_topic_};
  if (!imu_topic_.empty()) wanted.push_back(imu_topic_);
  if (has_tf) wanted.push_back("/tf_static");
  for (std::size_t k = 0; k < files_.size(); ++k) {
    File& file = *files_[k];
    std::size_t imu_index = 0;
    file.for_each(wanted, [&](const std::string& topic, const McapReader::MessageRef& ref,
                              std::int64_t row_id, const std::uint8_t* data, std::size_t size) {
      if (topic == radar_topic_) {
        radar.push_back({ref.log_time_ns, {k, ref, row_id}});
      } else if (topic == imu_topic_) {
        const std::string where =
            file.path() + " " + imu_topic_ + " message " + std::to_string(imu_index++);
        auto m = decode_imu_cdr(data, size, where);
        if (imu_frame_.empty()) imu_frame_ = m.frame_id;
        imu_.push_back(m.sample);
      } else {
        for (auto& t : decode_tf_message_cdr(data, size, file.path() + " /tf_static"))
          tf_static_.push_back(std::move(t));
      }
    });
  }
  // Storage order is recording order; the stamps are the sensor's. Both must agree on order.
  for (std::size_t i = 1; i < imu_.size(); ++i)
    if (imu_[i].t_us <= imu_[i - 1].t_us)
      throw InputError(path, imu_topic_ + " message " + std::to_string(i) + " is stamped " +
                                 std::to_string(imu_[i].t_us) + " us, not after the previous (" +
                                 std::to_string(imu_[i - 1].t_us) + " us): unsorted or duplicate");
  std::stable_sort(radar.begin(), radar.end(), [](const Stamped& a, const Stamped& b) {
    return a.log_time_ns < b.log_time_ns;
  });
  for (const auto& r : radar) scans_.push_back(r.ref);
  if (scans_.empty()) throw InputError(path, "no messages on " + radar_topic_);
  // The radar's frame_id, for joining it to the calibration tree.
  radar_frame_ = decode_bscan_cdr(files_[scans_[0].file]->read(scans_[0].mcap, scans_[0].row_id),
                                  path + " " + radar_topic_ + " message 0")
                     .frame_id;
  if (calib_path_.empty() && tf_static_.empty())
    throw InputError(path,
                     "no /tf_static in the bag for the extrinsics: pass --calib transforms.json");
  const fs::path p(path);
  const std::vector<fs::path> gt_candidates =
      fs::is_directory(p)
          ? std::vector<fs::path>{p / "gt_6dof.txt", p / "gt.txt"}
          : std::vector<fs::path>{fs::path(path + ".gt_6dof.txt"), fs::path(path + ".gt.txt")};
  for (const auto& g : gt_candidates)
    if (fs::exists(g)) {
      gt_path_ = g.string();
      break;
    }
}

RosbagSource::~RosbagSource() = default;

std::string RosbagSource::name() const {
  const fs::path p = fs::path(path_).lexically_normal();
  return (fs::is_directory(p) ? p.filename() : p.stem()).string();
}

PolarScan RosbagSource::scan(std::size_t i) const {
  const ScanRef& r = scans_.at(i);
  const std::string where =
      files_[r.file]->path() + " " + radar_topic_ + " message " + std::to_string(i);
  return decode_bscan_cdr(files_[r.file]->read(r.mcap, r.row_id), where).scan;
}

FrameTree RosbagSource::calibration() const {
  std::vector<FrameTransform> edges =
      calib_path_.empty() ? tf_static_ : read_transforms_json(calib_path_).edges();
  const FrameTree tree(edges);
  // FoMo's frame names are what set_extrinsics looks up; join the messages' frames to them.
  const auto alias = [&](const std::string& fomo_name, const std::string& frame) {
    if (!frame.empty() && frame != fomo_name && !tree.has_frame(fomo_name) && tree.has_frame(frame))
      edges.push_back({frame, fomo_name, Eigen::Isometry3d::Identity()});
  };
  alias("navtech", radar_frame_);
  alias("vectornav", imu_frame_);
  return FrameTree(edges);
}

std::optional<Trajectory> RosbagSource::ground_truth() const {
  if (gt_path_.empty()) return std::nullopt;
  return read_trajectory(gt_path_, TrajectoryFormat::kTum);
}

void write_mcap_session(const SequenceSource& src, const std::string& path,
                        McapWriter::Compression compression,
                        const std::function<void(std::size_t, std::size_t)>& progress) {
  McapWriter w(path, compression);
  const auto tf =
      w.add_channel("/tf_static", w.add_schema(kTfMsgName, "ros2msg", tf_msg_definition()), "cdr");
  const auto imu_ch = w.add_channel(
      "/vn100/data_raw", w.add_schema(kImuMsgName, "ros2msg", imu_msg_definition()), "cdr");
  const auto radar_ch = w.add_channel(
      "/radar/b_scan_msg", w.add_schema(kBScanMsgName, "ros2msg", bscan_msg_definition()), "cdr");
  const auto imu = src.imu();
  const std::size_t n = src.num_scans();
  const auto ns = [](std::int64_t t_us) {
    return static_cast<std::uint64_t>(std::max<std::int64_t>(0, t_us)) * 1000;
  };
  std::int64_t first_us = n > 0 ? src.scan(0).t_us : 0;
  if (!imu.empty()) first_us = std::min(first_us, imu.front().t_us);
  w.write(tf, ns(first_us), ns(first_us),
          encode_tf_message_cdr(src.calibration().edges(), first_us));
  std::size_t next_imu = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const PolarScan scan = src.scan(i);
    const std::int64_t end_us = scan.azimuth_t_us.empty() ? scan.t_us : scan.azimuth_t_us.back();
    for (; next_imu < imu.size() && imu[next_imu].t_us <= end_us; ++next_imu)
      w.write(imu_ch, ns(imu[next_imu].t_us), ns(imu[next_imu].t_us),
              encode_imu_cdr(imu[next_imu], "vectornav"));
    w.write(radar_ch, ns(end_us), ns(end_us), encode_bscan_cdr(scan, "navtech"));
    if (progress) progress(i + 1, n);
  }
  for (; next_imu < imu.size(); ++next_imu)
    w.write(imu_ch, ns(imu[next_imu].t_us), ns(imu[next_imu].t_us),
            encode_imu_cdr(imu[next_imu], "vectornav"));
  w.close();
  if (const auto gt = src.ground_truth())
    write_trajectory(path + ".gt_6dof.txt", *gt, TrajectoryFormat::kTum);
}

}  // namespace tiro::io
