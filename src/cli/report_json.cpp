#include "report_json.hpp"

#include <cmath>
#include <cstdio>

namespace tiro::cli {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json eval_to_json(const eval::EvalResult& r, const eval::EvalOptions& opt) {
  nlohmann::json j;
  j["alignment"] = eval::to_string(opt.alignment);
  j["planar"] = opt.planar;
  j["n_associated"] = r.n_associated;
  j["time_shift_s"] = r.time_shift_s;
  j["ape_rmse_m"] = number_or_null(r.ape_rmse_m);
  j["final_error_m"] = number_or_null(r.final_error_m);
  j["alignment_tilt_deg"] = number_or_null(r.alignment_tilt_deg);
  j["ref_path_length_m"] = r.ref_path_length_m;
  j["rte100_pct"] = number_or_null(r.rte100_pct);
  j["kitti_t_err_pct"] = number_or_null(r.kitti.t_err_pct);
  j["kitti_r_err_deg_per_100m"] = number_or_null(r.kitti.r_err_deg_per_100m);
  j["kitti_segments"] = r.kitti.segments;
  for (const auto& d : r.rte)
    j["rte"].push_back({{"delta_m", d.delta_m},
                        {"segments", d.segments},
                        {"rmse_m", number_or_null(d.rmse_m)},
                        {"rte_pct", number_or_null(d.rte_pct)}});
  for (const auto& k : r.kitti.per_length)
    j["kitti_per_length"].push_back({{"length_m", k.length_m},
                                     {"segments", k.segments},
                                     {"t_err_pct", number_or_null(k.t_err_pct)},
                                     {"r_err_deg_per_100m", number_or_null(k.r_err_deg_per_100m)}});
  return j;
}

std::string format_eval_table(const eval::EvalResult& r, const eval::EvalOptions& opt) {
  std::string s;
  char buf[256];
  std::snprintf(buf, sizeof buf, "associated poses   %d (time shift %+.3f s, align %s%s)\n",
                r.n_associated, r.time_shift_s, eval::to_string(opt.alignment).c_str(),
                opt.planar ? ", 2-D" : "");
  s += buf;
  std::snprintf(buf, sizeof buf,
                "reference length   %.1f m\nAPE RMSE           %.3f m\nfinal error        %.3f m\n",
                r.ref_path_length_m, r.ape_rmse_m, r.final_error_m);
  s += buf;
  std::snprintf(buf, sizeof buf,
                "KITTI              t_err %.4f %%   r_err %.4f deg/100m   (%d segments)\n",
                r.kitti.t_err_pct, r.kitti.r_err_deg_per_100m, r.kitti.segments);
  s += buf;
  s += "\n delta/len (m) | FoMo RTE %  segs | KITTI t_err %  r_err deg/100m  segs\n";
  for (std::size_t i = 0; i < std::max(r.rte.size(), r.kitti.per_length.size()); ++i) {
    const double d = i < r.rte.size() ? r.rte[i].delta_m : r.kitti.per_length[i].length_m;
    const double rte = i < r.rte.size() ? r.rte[i].rte_pct : NAN;
    const int rs = i < r.rte.size() ? r.rte[i].segments : 0;
    const auto k = i < r.kitti.per_length.size() ? r.kitti.per_length[i] : eval::KittiLength{};
    std::snprintf(buf, sizeof buf, " %13.0f | %10.4f  %4d | %13.4f  %14.4f  %4d\n", d, rte, rs,
                  k.t_err_pct, k.r_err_deg_per_100m, k.segments);
    s += buf;
  }
  return s;
}

}  // namespace tiro::cli
