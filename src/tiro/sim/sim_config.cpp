#include "tiro/sim/sim_config.hpp"

#include <cmath>
#include <stdexcept>

namespace tiro::sim {

SimulatorConfig make_simulator_config(const std::string& scenario, const std::string& season,
                                      std::uint64_t seed, const std::string& yaml_path) {
  SimulatorConfig c;
  try {
    c.scenario = default_scenario(scenario, parse_season(season), seed);
  } catch (const std::invalid_argument& e) {
    throw io::ConfigError(e.what());
  }
  if (!yaml_path.empty())
    io::load_yaml_config(yaml_path, c, [](SimulatorConfig& cc, io::YamlLoader& v) {
      visit_simulator_config(cc, v);
    });
  if (!(std::abs(c.imu.time_offset_ms) <= 1000))
    throw io::ConfigError(yaml_path + ": imu.time_offset_ms must be in -1000..1000");
  return c;
}

std::string simulator_config_yaml(const SimulatorConfig& cfg) {
  return io::dump_yaml_config(
      cfg, [](SimulatorConfig& c, io::YamlDumper& v) { visit_simulator_config(c, v); });
}

}  // namespace tiro::sim
