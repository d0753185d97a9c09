#include "tiro/io/imu_csv.hpp"

#include <cmath>
#include <cstdio>

#include "tiro/io/error.hpp"
#include "tiro/io/text_table.hpp"

namespace tiro::io {

std::vector<ImuSample> read_imu_csv(const std::string& path) {
  TableFormat f;
  f.delimiter = ',';
  f.columns = 7;
  f.header = true;
  const auto rows = read_numeric_table(path, f);
  require_increasing_time(path, rows);
  std::vector<ImuSample> out;
  out.reserve(rows.size());
  for (const auto& r : rows) {
    const auto& v = r.values;
    ImuSample s;
    s.t_us = std::llround(v[0]);
    s.gyro_rad_s = {v[1], v[2], v[3]};
    s.accel_m_s2 = {v[4], v[5], v[6]};
    out.push_back(s);
  }
  if (out.empty()) throw InputError(path, "IMU file has no samples");
  return out;
}

void write_imu_csv(const std::string& path, const std::vector<ImuSample>& samples) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw InputError(path, "cannot open for writing");
  std::fputs("t,ax,ay,az,lx,ly,lz\n", f);
  for (const auto& s : samples)
    std::fprintf(f, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(s.t_us),
                 s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z(), s.accel_m_s2.x(),
                 s.accel_m_s2.y(), s.accel_m_s2.z());
  std::fclose(f);
}

}  // namespace tiro::io
