// A FoMo session folder as a SequenceSource (scans decoded on demand).
#pragma once

#include "tiro/io/fomo_session.hpp"
#include "tiro/io/sequence_source.hpp"

namespace tiro::io {

class FomoSource : public SequenceSource {
 public:
  explicit FomoSource(const std::string& dir, const std::string& imu_sensor = "vectornav")
      : reader_(dir), imu_sensor_(imu_sensor) {}
  std::string name() const override;
  std::size_t num_scans() const override { return reader_.num_scans(); }
  PolarScan scan(std::size_t i) const override { return reader_.read_scan(i); }
  std::vector<ImuSample> imu() const override { return reader_.read_imu(imu_sensor_); }
  FrameTree calibration() const override { return reader_.read_calibration(); }
  /// gt_6dof.txt (written by the simulator) when present, else gt.txt (positions only), else none.
  std::optional<Trajectory> ground_truth() const override;
  const FomoSessionReader& reader() const { return reader_; }

 private:
  FomoSessionReader reader_;
  std::string imu_sensor_;
};

}  // namespace tiro::io
