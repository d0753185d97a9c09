// `import tiro`: the estimator, the readers and the evaluation for Python, on numpy arrays.
// Everything goes through the same C++ as the CLI (cli::make_method, io::open_sequence,
// eval::evaluate), so a Python loop over read_session() gives the CLI's trajectory bit for bit.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <optional>

#include "imu_offset.hpp"
#include "pipeline.hpp"
#include "report_json.hpp"
#include "tiro/core/odometry.hpp"
#include "tiro/io/error.hpp"
#include "tiro/io/frame_tree.hpp"
#include "tiro/io/open_sequence.hpp"
#include "tiro/io/trajectory_io.hpp"

namespace py = pybind11;
using namespace tiro;

namespace {

using U8Image = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;
using I64Array = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
using U16Array = py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast>;
using F64Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> matrix4(const Eigen::Isometry3d& T) {
  py::array_t<double> out({4, 4});
  auto m = out.mutable_unchecked<2>();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = T.matrix()(r, c);
  return out;
}

Eigen::Vector3d vector3(const F64Array& a, const char* what) {
  if (a.size() != 3) throw py::value_error(std::string(what) + " must have 3 values");
  const double* p = a.data();
  return {p[0], p[1], p[2]};
}

py::dict scan_to_dict(const PolarScan& s) {
  py::dict d;
  U8Image image({static_cast<py::ssize_t>(s.num_azimuths()), static_cast<py::ssize_t>(s.num_bins)});
  if (!s.intensity.empty())
    std::memcpy(image.mutable_data(), s.intensity.data(), s.intensity.size());
  d["image"] = image;
  d["azimuth_t_us"] = I64Array(s.azimuth_t_us.size(), s.azimuth_t_us.data());
  d["encoder"] = U16Array(s.encoder.size(), s.encoder.data());
  d["t_us"] = s.t_us;
  d["range_resolution_m"] = s.range_resolution_m;
  d["range_offset_m"] = s.range_offset_m;
  d["encoder_per_rev"] = s.encoder_per_rev;
  return d;
}

PolarScan scan_from_arrays(const U8Image& image, const I64Array& azimuth_t_us,
                           const U16Array& encoder, std::optional<std::int64_t> t_us,
                           double range_resolution_m, double range_offset_m, int encoder_per_rev) {
  if (image.ndim() != 2) throw py::value_error("image must be 2-D: azimuths x range bins");
  const auto rows = static_cast<std::size_t>(image.shape(0));
  if (static_cast<std::size_t>(azimuth_t_us.size()) != rows ||
      static_cast<std::size_t>(encoder.size()) != rows)
    throw py::value_error("azimuth_t_us and encoder need one entry per image row (" +
                          std::to_string(rows) + ")");
  if (rows == 0) throw py::value_error("the scan has no azimuths");
  PolarScan s;
  s.num_bins = static_cast<int>(image.shape(1));
  s.intensity.assign(image.data(), image.data() + image.size());
  s.azimuth_t_us.assign(azimuth_t_us.data(), azimuth_t_us.data() + rows);
  s.encoder.assign(encoder.data(), encoder.data() + rows);
  s.row_flag.assign(rows, 0);
  s.range_resolution_m = range_resolution_m;
  s.range_offset_m = range_offset_m;
  s.encoder_per_rev = encoder_per_rev;
  if (const std::string problem = azimuth_rows_problem(s); !problem.empty())
    throw py::value_error("azimuth_t_us / encoder: " + problem);
  // The readers' formula, so a scan passed from Python equals one read by the CLI.
  set_azimuths_from_encoder(s);
  s.t_us = t_us ? *t_us : s.azimuth_t_us.front();
  return s;
}

io::FrameTree tree_from(const py::object& calibration) {
  // None: the radar frame is the base frame (and the IMU keeps the configuration's extrinsic).
  if (calibration.is_none())
    return io::FrameTree({{"base_link", "navtech", Eigen::Isometry3d::Identity()}});
  if (py::isinstance<io::FrameTree>(calibration)) return calibration.cast<io::FrameTree>();
  return io::read_transforms_json(calibration.cast<std::string>());
}

class PyOdometry {
 public:
  PyOdometry(const std::string& method, const std::string& config, const py::object& calibration) {
    cli::RunOptions opt;
    opt.method = method;
    opt.config_path = config;
    method_ = cli::make_method(opt, tree_from(calibration), &config_yaml_);
  }
  void add_imu(std::int64_t t_us, const F64Array& gyro, const F64Array& accel) {
    ImuSample s;
    s.t_us = t_us;
    s.gyro_rad_s = vector3(gyro, "gyro_rad_s");
    s.accel_m_s2 = vector3(accel, "accel_m_s2");
    method_->add_imu(s);
  }
  std::int64_t imu_time_offset_us() const { return method_->imu_time_offset_us(); }
  py::dict add_scan(const U8Image& image, const I64Array& azimuth_t_us, const U16Array& encoder,
                    std::optional<std::int64_t> t_us, double range_resolution_m,
                    double range_offset_m, int encoder_per_rev) {
    const PolarScan scan = scan_from_arrays(image, azimuth_t_us, encoder, t_us, range_resolution_m,
                                            range_offset_m, encoder_per_rev);
    const ScanResult r = method_->add_scan(scan);
    const auto& d = r.diag;
    py::dict out;
    out["t_s"] = r.pose.t_s;
    out["pose"] = matrix4(r.pose.T_world_body);
    out["status"] = to_string(d.status);
    out["features"] = d.features;
    out["after_tilt_filter"] = d.after_tilt_filter;
    out["icp_iterations"] = d.icp_iterations;
    out["icp_correspondences"] = d.icp_correspondences;
    out["icp_rmse_m"] = d.icp_rmse_m;
    out["matched_submap"] = d.matched_submap;
    out["submaps"] = d.submaps;
    out["ms_total"] = d.ms_total;
    out["heading_innovation_deg"] = d.heading_innovation_deg;
    out["gyro_heading_rate_deg_s"] = d.gyro_heading_rate_deg_s;
    clock_check_.add(d.status == ScanStatus::kRegistered, d.gyro_heading_rate_deg_s,
                     d.heading_innovation_deg);
    return out;
  }
  /// The check of the IMU's clock over the scans so far, as `tiro run` writes it to summary.json.
  py::dict imu_clock() const {
    py::dict out;
    out["correlation"] = clock_check_.correlation();
    out["pairs"] = clock_check_.pairs();
    out["rms_heading_innovation_deg"] = clock_check_.rms_innovation_deg();
    out["registered_scans"] = clock_check_.registered_scans();
    const auto w = clock_check_.warning();
    out["warning"] = w ? py::object(py::str(*w)) : py::object(py::none());
    return out;
  }
  const std::string& config_yaml() const { return config_yaml_; }
  std::vector<std::string> warnings() const { return method_->warnings(); }

 private:
  std::unique_ptr<OdometryMethod> method_;
  std::string config_yaml_;
  cli::ImuClockCheck clock_check_;
};

py::object trajectory_array(const Trajectory& traj) {
  py::array_t<double> out({static_cast<py::ssize_t>(traj.size()), py::ssize_t(8)});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < traj.size(); ++i) {
    const auto& T = traj[i].T_world_body;
    const Eigen::Quaterniond q(T.rotation());
    const double row[8] = {traj[i].t_s,
                           T.translation().x(),
                           T.translation().y(),
                           T.translation().z(),
                           q.x(),
                           q.y(),
                           q.z(),
                           q.w()};
    for (int c = 0; c < 8; ++c) m(i, c) = row[c];
  }
  return out;
}

Trajectory trajectory_from(const py::object& obj, const std::string& format) {
  if (py::isinstance<py::str>(obj))
    return io::read_trajectory(obj.cast<std::string>(), io::parse_trajectory_format(format));
  const F64Array a = obj.cast<F64Array>();
  if (a.ndim() != 2 || a.shape(1) != 8)
    throw py::value_error("a trajectory array must be N x 8 (TUM rows: t x y z qx qy qz qw)");
  auto m = a.unchecked<2>();
  Trajectory t;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    StampedPose p;
    p.t_s = m(i, 0);
    p.T_world_body.translation() = Eigen::Vector3d(m(i, 1), m(i, 2), m(i, 3));
    p.T_world_body.linear() =
        Eigen::Quaterniond(m(i, 7), m(i, 4), m(i, 5), m(i, 6)).normalized().toRotationMatrix();
    t.push_back(p);
  }
  return t;
}

/// A recorded sequence; iterating it gives ("imu", (t_us, gyro, accel)), ("scan", dict) and
/// ("skip", reason) in the order `tiro run` feeds its method.
class PySession {
 public:
  PySession(const std::string& path, const std::string& format, const std::string& radar_topic,
            const std::string& imu_topic, const std::string& calib)
      : format_(format == "auto" ? io::detect_sequence_format(path)
                                 : io::parse_sequence_format(format)) {
    io::BagTopics topics{radar_topic, imu_topic};
    src_ = io::open_sequence(path, format_, topics, calib);
    imu_ = src_->imu();
  }
  std::string name() const { return src_->name(); }
  std::string format() const { return io::to_string(format_); }
  std::size_t num_scans() const { return src_->num_scans(); }
  bool has_imu() const { return src_->has_imu(); }
  py::dict scan(std::size_t i) const {
    if (i >= src_->num_scans()) throw py::index_error("scan index out of range");
    return scan_to_dict(src_->scan(i));
  }
  py::tuple imu() const {
    I64Array t(imu_.size());
    F64Array g({static_cast<py::ssize_t>(imu_.size()), py::ssize_t(3)}),
        a({static_cast<py::ssize_t>(imu_.size()), py::ssize_t(3)});
    auto gm = g.mutable_unchecked<2>();
    auto am = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < imu_.size(); ++i) {
      t.mutable_data()[i] = imu_[i].t_us;
      for (int k = 0; k < 3; ++k) {
        gm(i, k) = imu_[i].gyro_rad_s[k];
        am(i, k) = imu_[i].accel_m_s2[k];
      }
    }
    return py::make_tuple(t, g, a);
  }
  io::FrameTree calibration() const { return src_->calibration(); }
  py::object ground_truth() const {
    const auto gt = src_->ground_truth();
    return gt ? trajectory_array(*gt) : py::none();
  }
  /// How far the IMU's clock runs ahead of the radar's (Odometry.imu_time_offset_us): the feed
  /// gives the IMU up to each sweep's end plus it.
  std::int64_t imu_time_offset_us = 0;
  /// One step of the feed: the same rule as cli::MethodRun::feed and run_pipeline.
  py::tuple next() {
    if (!pending_.empty()) {
      py::tuple t = pending_.front();
      pending_.erase(pending_.begin());
      return t;
    }
    if (next_scan_ >= src_->num_scans()) throw py::stop_iteration();
    const std::size_t i = next_scan_++;
    std::optional<PolarScan> scan;
    try {
      scan = src_->scan(i);
    } catch (const io::InputError& e) {
      return py::make_tuple("skip", std::string(e.what()));
    }
    if (last_t_us_ && scan->t_us <= *last_t_us_)
      return py::make_tuple("skip",
                            "scan " + std::to_string(i) + " is not after the previous scan");
    last_t_us_ = scan->t_us;
    const std::size_t imu_end = imu_feed_end(imu_, next_imu_, *scan, imu_time_offset_us);
    const auto imu_item = [&](const ImuSample& s) {
      F64Array g(3), a(3);
      for (int k = 0; k < 3; ++k) {
        g.mutable_data()[k] = s.gyro_rad_s[k];
        a.mutable_data()[k] = s.accel_m_s2[k];
      }
      return py::make_tuple("imu", py::make_tuple(s.t_us, g, a));
    };
    while (next_imu_ < imu_end) pending_.push_back(imu_item(imu_[next_imu_++]));
    pending_.push_back(py::make_tuple("scan", scan_to_dict(*scan)));
    return next();
  }

 private:
  io::SequenceFormat format_;
  std::unique_ptr<io::SequenceSource> src_;
  std::vector<ImuSample> imu_;
  std::size_t next_scan_ = 0, next_imu_ = 0;
  std::optional<std::int64_t> last_t_us_;
  std::vector<py::tuple> pending_;
};

}  // namespace

PYBIND11_MODULE(tiro, m) {
  m.doc() = "tiro: tilt-aware radar-inertial odometry (the C++ library, on numpy arrays)";
  m.attr("__version__") = TIRO_VERSION;
  py::register_exception<io::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<io::ConfigError>(m, "ConfigError", PyExc_ValueError);

  py::class_<io::FrameTree>(m, "Calibration",
                            "Extrinsics as a frame tree (transforms.json, /tf_static)")
      .def(py::init([](const std::string& path) { return io::read_transforms_json(path); }),
           py::arg("transforms_json"))
      .def(
          "lookup",
          [](const io::FrameTree& t, const std::string& parent, const std::string& child) {
            try {
              return matrix4(t.lookup(parent, child));
            } catch (const std::out_of_range& e) {
              throw py::key_error(e.what());
            }
          },
          py::arg("parent"), py::arg("child"), "4x4 pose of frame child in frame parent");

  py::class_<PyOdometry>(
      m, "Odometry",
      "One odometry method: tiro (default), its ablations, radar-only, gyro-prior, cfear, orora")
      .def(py::init<const std::string&, const std::string&, const py::object&>(),
           py::arg("method") = "tiro", py::arg("config") = "", py::arg("calibration") = py::none(),
           "config: an odometry YAML on top of the method's defaults; calibration: a Calibration "
           "or a transforms.json path")
      .def("add_imu", &PyOdometry::add_imu, py::arg("t_us"), py::arg("gyro_rad_s"),
           py::arg("accel_m_s2"),
           "one IMU sample, stamped on the IMU's clock; before each add_scan, feed the samples up "
           "to the sweep's last azimuth stamp plus imu_time_offset_us")
      .def_property_readonly(
          "imu_time_offset_us", [](const PyOdometry& o) { return o.imu_time_offset_us(); },
          "imu.time_offset_ms of the configuration, in microseconds (0 for radar-only methods)")
      .def("add_scan", &PyOdometry::add_scan, py::arg("image"), py::arg("azimuth_t_us"),
           py::arg("encoder"), py::arg("t_us") = py::none(), py::arg("range_resolution_m") = 0.0438,
           py::arg("range_offset_m") = 0.0, py::arg("encoder_per_rev") = 5600,
           "image: azimuths x bins uint8; returns a dict with t_s, pose (4x4 T_world_base), status "
           "and diagnostics")
      .def_property_readonly("config_yaml", &PyOdometry::config_yaml)
      .def_property_readonly("warnings", &PyOdometry::warnings)
      .def_property_readonly("imu_clock", &PyOdometry::imu_clock,
                             "the check of the IMU's clock over the scans so far (correlation, "
                             "pairs, rms_heading_innovation_deg, registered_scans, warning or "
                             "None), as tiro run writes it to summary.json");

  py::class_<PySession>(m, "Session")
      .def_property_readonly("name", &PySession::name)
      .def_property_readonly("format", &PySession::format)
      .def_property_readonly("has_imu", &PySession::has_imu)
      .def_property_readonly("calibration", &PySession::calibration)
      .def_property_readonly("ground_truth", &PySession::ground_truth, "N x 8 TUM rows, or None")
      .def_property_readonly("imu", &PySession::imu, "(t_us, gyro N x 3, accel N x 3)")
      .def_readwrite("imu_time_offset_us", &PySession::imu_time_offset_us,
                     "set it to Odometry.imu_time_offset_us before iterating when the config has "
                     "imu.time_offset_ms: the IMU is then fed up to each sweep's end plus it")
      .def("__len__", &PySession::num_scans)
      .def("scan", &PySession::scan, py::arg("index"))
      .def("__iter__", [](PySession& s) -> PySession& { return s; })
      .def("__next__", &PySession::next);

  m.def(
      "read_session",
      [](const std::string& path, const std::string& format, const std::string& radar_topic,
         const std::string& imu_topic, const std::string& calib) {
        return std::make_unique<PySession>(path, format, radar_topic, imu_topic, calib);
      },
      py::arg("path"), py::arg("format") = "auto", py::arg("radar_topic") = "",
      py::arg("imu_topic") = "", py::arg("calib") = "",
      "Opens anything `tiro run` reads (FoMo folder, ROS 2 bag, Boreas, Oxford)");

  m.def(
      "evaluate",
      [](const py::object& gt, const py::object& est, const std::string& align, bool planar,
         bool time_offset, double max_diff_s, const std::string& format) {
        eval::EvalOptions opt;
        opt.alignment = eval::parse_alignment(align);
        opt.planar = planar;
        opt.estimate_time_offset = time_offset;
        opt.max_time_diff_s = max_diff_s;
        opt.associate_by_index = format == "kitti";
        const auto r =
            eval::evaluate(trajectory_from(gt, format), trajectory_from(est, format), opt);
        return py::module_::import("json").attr("loads")(cli::eval_to_json(r, opt).dump());
      },
      py::arg("gt"), py::arg("est"), py::arg("align") = "kabsch", py::arg("planar") = false,
      py::arg("time_offset") = false, py::arg("max_diff_s") = 0.05, py::arg("format") = "tum",
      "gt, est: N x 8 TUM arrays or trajectory files; returns the dict of `tiro eval --json`");

  m.def(
      "write_trajectory",
      [](const std::string& path, const F64Array& t_s, const F64Array& poses,
         const std::string& format) {
        if (poses.ndim() != 3 || poses.shape(1) != 4 || poses.shape(2) != 4 ||
            poses.shape(0) != t_s.size())
          throw py::value_error("poses must be N x 4 x 4 with one t_s each");
        auto m4 = poses.unchecked<3>();
        Trajectory traj(static_cast<std::size_t>(t_s.size()));
        for (std::size_t i = 0; i < traj.size(); ++i) {
          traj[i].t_s = t_s.data()[i];
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) traj[i].T_world_body.matrix()(r, c) = m4(i, r, c);
        }
        io::write_trajectory(path, traj, io::parse_trajectory_format(format));
      },
      py::arg("path"), py::arg("t_s"), py::arg("poses"), py::arg("format") = "tum",
      "Writes poses (N x 4 x 4) stamped t_s (N) as tum, kitti or boreas, with the CLI's writer");
}
