// Figures are drawn by matplotlib (Debian's python3-matplotlib, run as /usr/bin/python3) from
// CSV files that tiro writes; nothing here draws pixels itself.
#pragma once

#include <string>
#include <vector>

#include "tiro/sim/simulator.hpp"

namespace tiro::cli {

/// Runs scripts/figures.py with the arguments; returns false (and prints why) if it fails.
bool run_figure_script(const std::vector<std::string>& args);

/// out/pictures/: top view of the world with the trajectory coloured by pitch, and Cartesian
/// images of the chosen scans (default: the steepest-pitch scan and a few others) with the
/// vehicle's roll/pitch printed on them.
void write_sim_pictures(const sim::Simulator& simulator, const std::string& session_dir,
                        std::vector<int> scans);

}  // namespace tiro::cli
