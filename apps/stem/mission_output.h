#pragma once
// Files written for one mission (stem run, stem bench): summary.json, trajectory.csv, timings.csv,
// explored.csv and topdown.png. Key names are documented in docs/outputs.md.

#include <nlohmann/json.hpp>
#include <string>

#include "stem/mission/mission.h"
#include "topdown_plot.h"

namespace stem::app {

/// The summary of a mission as JSON (the keys of summary.json and of episodes.csv columns).
nlohmann::json summaryJson(const mission::MissionResult& result);
/// Writes the five output files into `directory` (created if needed). Throws stem::Error naming
/// the file that cannot be written.
void writeMissionOutputs(const mission::Mission& mission, const std::string& directory);
/// The top-down picture of a finished mission.
TopdownData topdownData(const mission::Mission& mission);

}  // namespace stem::app
