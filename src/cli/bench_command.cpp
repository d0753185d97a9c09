// `tiro bench`: methods x simulated sequences, run in parallel, resumable, scored in process,
// then results.csv and a Markdown report with matplotlib figures.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "figures.hpp"
#include "pipeline.hpp"
#include "tiro/core/geometry.hpp"
#include "tiro/io/fomo_session.hpp"
#include "tiro/io/fomo_source.hpp"
#include "tiro/sim/sim_config.hpp"

namespace tiro::cli {
namespace {

struct Sequence {
  std::string scenario, trajectory, season;
  std::uint64_t seed;
  double duration_s;
  /// Empty: tiro's simulator. Otherwise a FoMo session folder written by the independent
  /// world's gen.py (generated once, then reused).
  std::string session_dir;
  std::string name() const {
    std::string n = scenario + "_" + season + "_s" + std::to_string(seed);
    // A cut sequence is another sequence: its runs must not be resumed as the full one's.
    if (duration_s > 0) n += "_first" + std::to_string(int(duration_s)) + "s";
    return n;
  }
};

const char* kSeasons[4] = {"summer", "fall", "winter", "spring"};

// The paper's protocol: 11 Red-like and 9 Orange-like runs over four seasons, distinct seeds.
// Red and orange runs are interleaved so that an interrupted benchmark still holds complete
// method sets for both trajectory types; re-running resumes it.
std::vector<Sequence> paper_protocol() {
  std::vector<Sequence> s;
  for (int i = 0; i < 11; ++i) {
    s.push_back({"red", "red", kSeasons[i % 4], std::uint64_t(1 + i), 0, ""});
    if (i < 9)
      s.push_back({"orange", "orange", kSeasons[(i + 2) % 4], std::uint64_t(101 + i), 0, ""});
  }
  return s;
}

// CI-sized: one red loop and one orange-like quarry section (downhill, ditch, slip).
std::vector<Sequence> quick_protocol() {
  return {{"red", "red", "summer", 1, 0, ""}, {"quarry", "orange", "winter", 2, 0, ""}};
}

// The independent world (../shared/independent_world/gen.py, its own terrain, radar, IMU and
// conventions): loop (flat, urban), ditch (escarpment, trench, side slip) and quarry (summer and
// winter), seeds 1..seeds. Sessions are cached under OUT/sessions/.
std::vector<Sequence> independent_protocol(const std::string& out, int seeds) {
  std::vector<Sequence> s;
  const std::pair<const char*, const char*> kinds[] = {
      {"loop", "summer"}, {"ditch", "summer"}, {"quarry", "summer"}, {"quarry", "winter"}};
  for (int seed = 1; seed <= seeds; ++seed)
    for (const auto& [kind, season] : kinds) {
      Sequence q{std::string("iw-") + kind,
                 kind == std::string("loop") ? "red" : "orange",
                 season,
                 std::uint64_t(seed),
                 0,
                 ""};
      q.session_dir = out + "/sessions/" + q.name();
      s.push_back(q);
    }
  return s;
}

// Runs gen.py for a session that is not cached yet. The folder appears only once complete.
void generate_independent_session(const Sequence& seq, const std::string& generator) {
  namespace fs = std::filesystem;
  if (fs::exists(fs::path(seq.session_dir) / "gt.txt")) return;
  const std::string partial = seq.session_dir + ".partial";
  fs::remove_all(partial);
  fs::create_directories(fs::path(seq.session_dir).parent_path());
  const std::string cmd = "/usr/bin/python3 '" + generator + "' --kind " + seq.scenario.substr(3) +
                          " --season " + seq.season + " --seed " + std::to_string(seq.seed) +
                          " --out '" + partial + "' > '" + partial + ".log' 2>&1";
  if (std::system(cmd.c_str()) != 0)
    throw std::runtime_error("independent world generator failed for " + seq.name() + " (see " +
                             partial + ".log)");
  fs::remove_all(seq.session_dir);
  fs::rename(partial, seq.session_dir);
}

// --variant NAME=METHOD:FILE: METHOD run with FILE on top of its preset, named NAME.
struct Variant {
  std::string name, method, config_path;
};

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Parses and checks one --variant, and keeps a copy of its YAML under OUT/variants/, which the
// runs read. Resuming a folder whose copy differs would mix two configurations under one name,
// so that is refused. Throws std::runtime_error with the reason.
Variant make_variant(const std::string& spec, const std::string& out) {
  namespace fs = std::filesystem;
  const auto eq = spec.find('='), colon = spec.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || colon == std::string::npos)
    throw std::runtime_error("expected NAME=METHOD:FILE, e.g. guard=tiro:guard.yaml");
  Variant v{spec.substr(0, eq), spec.substr(eq + 1, colon - eq - 1), spec.substr(colon + 1)};
  const auto known = all_method_names();
  if (v.name.empty() || v.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVW"
                                                 "XYZ0123456789_.-") != std::string::npos)
    throw std::runtime_error("the name '" + v.name + "' must be letters, digits, '_', '.' or '-'");
  if (std::find(known.begin(), known.end(), v.name) != known.end())
    throw std::runtime_error("the name '" + v.name + "' is a method's; choose another");
  if (std::find(known.begin(), known.end(), v.method) == known.end())
    throw std::runtime_error("unknown method '" + v.method + "'");
  if (!fs::is_regular_file(v.config_path))
    throw std::runtime_error("configuration file " + v.config_path + " not found");
  RunOptions opt;
  opt.method = v.method;
  opt.config_path = v.config_path;
  check_method_config(opt);  // names the user's file in its message
  const fs::path copy = fs::path(out) / "variants" / (v.name + ".yaml");
  const std::string text = file_text(v.config_path);
  if (fs::exists(copy) && file_text(copy) != text)
    throw std::runtime_error(copy.string() + " holds another configuration for '" + v.name +
                             "', which its finished runs used; pass another --out or name");
  fs::create_directories(copy.parent_path());
  std::ofstream(copy, std::ios::binary) << text;
  v.config_path = copy.string();
  return v;
}

double num(const nlohmann::json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN;
}

void write_truth_csv(const Trajectory& gt, const std::string& path) {
  std::ofstream f(path);
  f << "t_s,x,y,z,roll_deg,pitch_deg\n";
  for (const auto& p : gt) {
    const Eigen::Vector3d rpy = roll_pitch_yaw(p.T_world_body.linear());
    const Eigen::Vector3d x = p.T_world_body.translation();
    f << std::fixed << p.t_s << "," << x.x() << "," << x.y() << "," << x.z() << ","
      << rad2deg(rpy.x()) << "," << rad2deg(rpy.y()) << "\n";
  }
}

void write_truth_csv(const sim::Simulator& s, const std::string& path) {
  std::ofstream f(path);
  f << "t_s,x,y,z,roll_deg,pitch_deg\n";
  const auto& gt = s.truth();
  const double t0 = double(s.config().start_time_us) * 1e-6;
  for (std::size_t k = 0; k < gt.t_s.size(); k += std::size_t(gt.rate_hz / 10)) {
    const Eigen::Vector3d rpy = roll_pitch_yaw(gt.orientation[k].toRotationMatrix());
    f << std::fixed << t0 + gt.t_s[k] << "," << gt.position[k].x() << "," << gt.position[k].y()
      << "," << gt.position[k].z() << "," << rad2deg(rpy.x()) << "," << rad2deg(rpy.y()) << "\n";
  }
}

}  // namespace

Runner add_bench_command(CLI::App& app) {
  struct Args {
    std::string out = "out/bench";
    bool quick = false, no_report = false, report_only = false;
    std::vector<std::string> methods, variant_specs;
    double duration_s = 0;
    int jobs = 0;
    std::string suite = "paper";
    int seeds = 3;
    std::string generator = std::string(TIRO_SOURCE_DIR) + "/../shared/independent_world/gen.py";
  };
  auto a = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "bench", "Benchmark methods x simulated sequences (the paper's protocol by default)");
  cmd->add_option("--out", a->out, "output folder (re-running resumes: finished runs are kept)");
  cmd->add_flag("--quick", a->quick,
                "CI-sized: one red and one orange-like (quarry) run per method");
  cmd->add_option("--methods", a->methods, "methods to run (default: all implemented)")
      ->delimiter(',')
      ->check(CLI::IsMember(all_method_names()));
  cmd->add_option("--variant", a->variant_specs,
                  "NAME=METHOD:FILE: also run METHOD with the YAML FILE on top of its preset, "
                  "named NAME in the results (repeatable), e.g. guard=tiro:guard.yaml")
      ->take_all();
  cmd->add_option("--duration", a->duration_s,
                  "simulated suites: only the first S seconds of each sequence (a smoke test; "
                  "its runs are kept apart from the full sequences')")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--jobs", a->jobs,
                  "sequences simulated in parallel, each streamed into all methods (default: "
                  "number of cores)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--suite", a->suite,
                  "paper: tiro's simulator, the paper's protocol; independent: the independent "
                  "world's loop, ditch and quarry (summer, winter), generated once by gen.py "
                  "into OUT/sessions (slow: minutes per session, not for CI)")
      ->check(CLI::IsMember({"paper", "independent"}));
  cmd->add_option("--seeds", a->seeds, "independent suite: seeds 1..N per kind (default 3)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--generator", a->generator,
                  "independent suite: path of gen.py (default ../shared/independent_world/gen.py)");
  cmd->add_flag("--no-report", a->no_report, "skip the figures and report");
  cmd->add_flag("--report-only", a->report_only,
                "run nothing: collect the finished runs of OUT into results.csv and the report");
  return [a]() {
    namespace fs = std::filesystem;
    std::vector<std::string> methods = a->methods;
    if (methods.empty()) {
      methods = all_method_names();
    }
    if (a->suite == "independent" && a->quick) {
      std::fprintf(stderr, "tiro bench: --quick is for the paper suite\n");
      return 2;
    }
    if (a->suite == "independent" && !fs::exists(a->generator)) {
      std::fprintf(stderr,
                   "tiro bench: independent world generator %s not found (pass --generator)\n",
                   a->generator.c_str());
      return 2;
    }
    if (a->suite == "independent" && a->duration_s > 0) {
      std::fprintf(stderr, "tiro bench: --duration is for the simulated suites\n");
      return 2;
    }
    std::vector<Variant> variants;
    for (const auto& spec : a->variant_specs) {
      try {
        variants.push_back(make_variant(spec, a->out));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "tiro bench: --variant %s: %s\n", spec.c_str(), e.what());
        return 2;
      }
      for (std::size_t k = 0; k + 1 < variants.size(); ++k)
        if (variants[k].name == variants.back().name) {
          std::fprintf(stderr, "tiro bench: --variant %s: the name is given twice\n", spec.c_str());
          return 2;
        }
      methods.push_back(variants.back().name);
    }
    auto seqs = a->suite == "independent" ? independent_protocol(a->out, a->seeds)
                : a->quick                ? quick_protocol()
                                          : paper_protocol();
    for (auto& q : seqs) q.duration_s = a->duration_s;
    struct Job {
      Sequence seq;
      std::string method;
    };
    std::vector<Job> jobs;
    for (const auto& s : seqs)
      for (const auto& m : methods) jobs.push_back({s, m});
    fs::create_directories(a->out);
    std::mutex print_mutex;
    std::atomic<int> done{0}, skipped{0};
    const int threads = a->jobs > 0 ? a->jobs : int(std::thread::hardware_concurrency());
    std::printf("tiro bench: %zu sequences x %zu methods = %zu runs on %d threads -> %s\n",
                seqs.size(), methods.size(), jobs.size(), threads, a->out.c_str());
    // One worker task per sequence: the sequence is simulated once and streamed into every
    // method that has not finished on it yet (the simulator costs more than the methods).
    // Tasks are taken in protocol order, so runs finish in that order.
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t i = next++; i < seqs.size() && !a->report_only; i = next++) {
        const Sequence& seq = seqs[i];
        const fs::path seq_dir = fs::path(a->out) / "runs" / seq.name();
        std::vector<std::string> todo;
        for (const auto& m : methods) {
          if (fs::exists(seq_dir / m / "summary.json")) {
            ++skipped;
            ++done;
          } else {
            todo.push_back(m);
          }
        }
        if (todo.empty()) continue;
        std::unique_ptr<io::SequenceSource> source;
        fs::create_directories(seq_dir);
        try {
          if (seq.session_dir.empty()) {
            auto cfg = sim::make_simulator_config(seq.scenario, seq.season, seq.seed);
            if (seq.duration_s > 0) cfg.max_duration_s = seq.duration_s;
            auto sim = std::make_unique<sim::Simulator>(cfg);
            if (!fs::exists(seq_dir / "truth.csv"))
              write_truth_csv(*sim, (seq_dir / "truth.csv").string());
            source = std::move(sim);
          } else {
            generate_independent_session(seq, a->generator);
            source = std::make_unique<io::FomoSource>(seq.session_dir);
            if (!fs::exists(seq_dir / "truth.csv"))
              write_truth_csv(io::FomoSessionReader(seq.session_dir).read_ground_truth(),
                              (seq_dir / "truth.csv").string());
          }
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(print_mutex);
          std::fprintf(stderr, "tiro bench: %s: %s\n", seq.name().c_str(), e.what());
          continue;  // its runs stay missing; the exit code says so
        }
        const io::SequenceSource& simulator = *source;
        std::vector<std::unique_ptr<MethodRun>> runs(todo.size());
        std::vector<std::string> errors(todo.size());
        for (std::size_t k = 0; k < todo.size(); ++k) {
          RunOptions opt;
          opt.method = todo[k];
          for (const auto& v : variants)
            if (v.name == todo[k]) {
              opt.method = v.method;
              opt.config_path = v.config_path;
              opt.label = v.name;
            }
          opt.progress = false;
          opt.print_config = false;
          const fs::path tmp = (seq_dir / todo[k]).string() + ".partial";
          fs::remove_all(tmp);
          try {
            runs[k] = std::make_unique<MethodRun>(simulator, opt, tmp.string());
          } catch (const std::exception& e) {
            errors[k] = e.what();
          }
        }
        try {
          const std::vector<ImuSample> imu = simulator.imu();
          for (std::size_t n = 0; n < simulator.num_scans(); ++n) {
            const auto t0 = std::chrono::steady_clock::now();
            const PolarScan scan = simulator.scan(n);
            const double sim_ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
            for (auto& r : runs)
              if (r) r->feed(scan, imu, sim_ms);
          }
        } catch (const std::exception& e) {
          for (auto& r : runs)
            if (r) r->stop(e.what());
        }
        for (std::size_t k = 0; k < todo.size(); ++k) {
          const fs::path dir = seq_dir / todo[k];
          const fs::path tmp = dir.string() + ".partial";
          RunSummary s;
          if (runs[k]) {
            s = runs[k]->finish(simulator);
            runs[k].reset();
          } else {
            s.error = errors[k];
            fs::create_directories(tmp);
            std::ofstream(tmp / "summary.json")
                << nlohmann::json{{"method", todo[k]}, {"error", s.error}}.dump(2);
          }
          fs::remove_all(dir);
          fs::rename(tmp, dir);  // a run counts as finished only once complete
          std::lock_guard<std::mutex> lock(print_mutex);
          std::printf("[%3d/%zu] %-22s %-20s RTE %6.2f %%  %s\n", ++done, jobs.size(),
                      seq.name().c_str(), todo[k].c_str(), s.eval3d ? s.eval3d->rte100_pct : NAN,
                      s.error.c_str());
          std::fflush(stdout);
        }
      }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < std::max(1, threads); ++k) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    // Collect.
    std::ofstream csv(fs::path(a->out) / "results.csv");
    csv << "method,sequence,trajectory,season,seed,rte100_pct,rte100_2d_pct,kitti_t_err_pct,kitti_"
           "r_err_deg_per_100m,"
           "ape_rmse_m,ape_rmse_2d_m,final_error_m,path_length_m,failed,median_ms_per_scan,scans,"
           "registration_failures\n";
    int failed_runs = 0, missing = 0;
    for (const auto& job : jobs) {
      const fs::path dir = fs::path(a->out) / "runs" / job.seq.name() / job.method;
      nlohmann::json j;
      try {
        std::ifstream in(dir / "summary.json");
        j = nlohmann::json::parse(in);
      } catch (...) {
        ++missing;  // not run yet (or interrupted): left out of results.csv
        continue;
      }
      const double len = j.contains("eval_3d") ? num(j["eval_3d"], "ref_path_length_m") : NAN;
      const double fin = num(j, "final_error_m");
      // Failed: aborted, no score, or ending farther off than 10 % of the distance travelled.
      const bool failed = j.contains("error") || !std::isfinite(fin) || fin > 0.1 * len;
      failed_runs += failed;
      char line[1024];
      std::snprintf(line, sizeof line,
                    "%s,%s,%s,%s,%llu,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.1f,%d,%.3f,%d,%d\n",
                    job.method.c_str(), job.seq.name().c_str(), job.seq.trajectory.c_str(),
                    job.seq.season.c_str(), (unsigned long long)job.seq.seed, num(j, "rte100_pct"),
                    num(j, "rte100_2d_pct"), num(j, "kitti_t_err_pct"),
                    num(j, "kitti_r_err_deg_per_100m"), num(j, "ape_rmse_m"),
                    num(j, "ape_rmse_2d_m"), fin, len, failed ? 1 : 0, num(j, "median_ms_per_scan"),
                    j.value("scans", 0), j.value("registration_failures", 0));
      csv << line;
    }
    csv.close();
    std::printf(
        "tiro bench: %zu runs (%d resumed), %d failed/diverged, %d missing -> %s/results.csv\n",
        jobs.size(), skipped.load(), failed_runs, missing, a->out.c_str());
    std::ofstream(fs::path(a->out) / "bench_meta.json") << nlohmann::json{
        {"protocol", a->suite == "independent" ? "independent"
                     : a->quick                ? "quick"
                                               : "paper"},
        {"runs_expected", jobs.size()},
        {"runs_missing", missing},
        {"methods", methods},
        {"variants",
         [&] {
           nlohmann::json j = nlohmann::json::object();
           for (const auto& v : variants)
             j[v.name] = {{"method", v.method}, {"config", v.config_path}};
           return j;
         }()},
        {"duration_s", a->duration_s},
        {"sequences", seqs.size()}}.dump(2);
    if (!a->no_report && !run_figure_script({"bench", a->out})) return 1;
    return (missing == 0 || a->report_only) ? 0 : 1;
  };
}

}  // namespace tiro::cli
