#include "tiro/io/ros2_messages.hpp"

#include <cmath>

#include "tiro/io/cdr.hpp"

namespace tiro::io {

const char* const kImuMsgName = "sensor_msgs/msg/Imu";
const char* const kTfMsgName = "tf2_msgs/msg/TFMessage";
const char* const kBScanMsgName = "navtech_msgs/msg/RadarBScanMsg";

namespace {

const char* const kHeaderDef =
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n";

void write_header(CdrWriter& w, std::int64_t t_us, const std::string& frame_id) {
  // Floor division keeps nanosec in [0, 1e9) for stamps before 1970 too.
  std::int64_t sec = t_us / 1000000, us = t_us % 1000000;
  if (us < 0) {
    us += 1000000;
    --sec;
  }
  w.write<std::int32_t>(static_cast<std::int32_t>(sec));
  w.write<std::uint32_t>(static_cast<std::uint32_t>(us * 1000));
  w.write_string(frame_id);
}

std::int64_t read_header(CdrReader& r, std::string* frame_id) {
  const auto sec = r.read<std::int32_t>("header.stamp.sec");
  const auto nsec = r.read<std::uint32_t>("header.stamp.nanosec");
  *frame_id = r.read_string("header.frame_id");
  return std::int64_t(sec) * 1000000 + std::int64_t(nsec / 1000);
}

}  // namespace

std::string imu_msg_definition() {
  return std::string(
             "std_msgs/Header header\n"
             "geometry_msgs/Quaternion orientation\n"
             "float64[9] orientation_covariance\n"
             "geometry_msgs/Vector3 angular_velocity\n"
             "float64[9] angular_velocity_covariance\n"
             "geometry_msgs/Vector3 linear_acceleration\n"
             "float64[9] linear_acceleration_covariance\n") +
         kHeaderDef +
         "================================================================================\n"
         "MSG: geometry_msgs/Quaternion\n"
         "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
         "================================================================================\n"
         "MSG: geometry_msgs/Vector3\n"
         "float64 x\nfloat64 y\nfloat64 z\n";
}

std::string tf_msg_definition() {
  return std::string(
             "geometry_msgs/TransformStamped[] transforms\n"
             "================================================================================\n"
             "MSG: geometry_msgs/TransformStamped\n"
             "std_msgs/Header header\n"
             "string child_frame_id\n"
             "geometry_msgs/Transform transform\n") +
         kHeaderDef +
         "================================================================================\n"
         "MSG: geometry_msgs/Transform\n"
         "geometry_msgs/Vector3 translation\n"
         "geometry_msgs/Quaternion rotation\n"
         "================================================================================\n"
         "MSG: geometry_msgs/Vector3\n"
         "float64 x\nfloat64 y\nfloat64 z\n"
         "================================================================================\n"
         "MSG: geometry_msgs/Quaternion\n"
         "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
}

std::string bscan_msg_definition() {
  return std::string(
             "sensor_msgs/Image b_scan_img\n"
             "uint16[] encoder_values\n"
             "uint64[] timestamps\n"
             "================================================================================\n"
             "MSG: sensor_msgs/Image\n"
             "std_msgs/Header header\n"
             "uint32 height\n"
             "uint32 width\n"
             "string encoding\n"
             "uint8 is_bigendian\n"
             "uint32 step\n"
             "uint8[] data\n") +
         kHeaderDef;
}

ImuMessage decode_imu_cdr(const std::uint8_t* data, std::size_t size, const std::string& name) {
  CdrReader r(data, size, name);
  ImuMessage m;
  m.sample.t_us = read_header(r, &m.frame_id);
  double skip[9];
  r.read_doubles(skip, 4, "orientation");
  r.read_doubles(skip, 9, "orientation_covariance");
  double w[3], cov[9], a[3];
  r.read_doubles(w, 3, "angular_velocity");
  r.read_doubles(cov, 9, "angular_velocity_covariance");
  r.read_doubles(a, 3, "linear_acceleration");
  r.read_doubles(cov, 9, "linear_acceleration_covariance");
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(w[i]) || !std::isfinite(a[i]))
      throw InputError(name, "non-finite angular velocity or linear acceleration");
  m.sample.gyro_rad_s = {w[0], w[1], w[2]};
  m.sample.accel_m_s2 = {a[0], a[1], a[2]};
  return m;
}

std::vector<std::uint8_t> encode_imu_cdr(const ImuSample& s, const std::string& frame_id) {
  CdrWriter w;
  write_header(w, s.t_us, frame_id);
  // Orientation unknown: ROS's convention is covariance[0] = -1.
  for (double v : {0.0, 0.0, 0.0, 1.0}) w.write<double>(v);
  for (int i = 0; i < 9; ++i) w.write<double>(i == 0 ? -1.0 : 0.0);
  for (int i = 0; i < 3; ++i) w.write<double>(s.gyro_rad_s[i]);
  for (int i = 0; i < 9; ++i) w.write<double>(0.0);
  for (int i = 0; i < 3; ++i) w.write<double>(s.accel_m_s2[i]);
  for (int i = 0; i < 9; ++i) w.write<double>(0.0);
  return w.take();
}

std::vector<FrameTransform> decode_tf_message_cdr(const std::uint8_t* data, std::size_t size,
                                                  const std::string& name) {
  CdrReader r(data, size, name);
  const auto n = r.read<std::uint32_t>("transforms length");
  if (n > size / 64) throw InputError(name, "TFMessage claims more transforms than it can hold");
  std::vector<FrameTransform> out;
  for (std::uint32_t i = 0; i < n; ++i) {
    FrameTransform t;
    read_header(r, &t.from);
    t.to = r.read_string("child_frame_id");
    double p[3], q[4];
    r.read_doubles(p, 3, "translation");
    r.read_doubles(q, 4, "rotation");
    for (double v : p)
      if (!std::isfinite(v))
        throw InputError(name, "non-finite translation " + t.from + " -> " + t.to);
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!std::isfinite(norm) || std::abs(norm - 1) > 1e-3)
      throw InputError(name, "rotation " + t.from + " -> " + t.to +
                                 " is not a unit quaternion (norm " + std::to_string(norm) + ")");
    t.T_from_to.linear() =
        Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
    t.T_from_to.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    out.push_back(t);
  }
  return out;
}

std::vector<std::uint8_t> encode_tf_message_cdr(const std::vector<FrameTransform>& transforms,
                                                std::int64_t stamp_us) {
  CdrWriter w;
  w.write<std::uint32_t>(static_cast<std::uint32_t>(transforms.size()));
  for (const auto& t : transforms) {
    write_header(w, stamp_us, t.from);
    w.write_string(t.to);
    const Eigen::Vector3d p = t.T_from_to.translation();
    const Eigen::Quaterniond q(t.T_from_to.rotation());
    for (double v : {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}) w.write<double>(v);
  }
  return w.take();
}

std::vector<std::uint8_t> encode_bscan_cdr(const PolarScan& scan, const std::string& frame_id) {
  CdrWriter w;
  write_header(w, scan.azimuth_t_us.empty() ? scan.t_us : scan.azimuth_t_us.front(), frame_id);
  w.write<std::uint32_t>(static_cast<std::uint32_t>(scan.num_azimuths()));
  w.write<std::uint32_t>(static_cast<std::uint32_t>(scan.num_bins));
  w.write_string("8UC1");
  w.write<std::uint8_t>(0);
  w.write<std::uint32_t>(static_cast<std::uint32_t>(scan.num_bins));
  w.write_sequence(scan.intensity.data(), scan.intensity.size());
  w.write_sequence(scan.encoder.data(), scan.encoder.size());
  std::vector<std::uint64_t> ns(scan.num_azimuths());
  for (std::size_t a = 0; a < ns.size(); ++a)
    ns[a] = static_cast<std::uint64_t>(scan.azimuth_t_us[a]) * 1000;
  w.write_sequence(ns.data(), ns.size());
  return w.take();
}

}  // namespace tiro::io
