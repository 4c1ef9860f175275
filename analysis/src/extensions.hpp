#pragma once
// The extension builders of `diagnose --extend` (extensions.cpp): one per effect of the catalogue
// that has a simulation extension, in a table from effect id to builder. A builder reads the
// diagnosis, the measured target and the database's soils and adds the specs to run (or, for
// plate_size_effect, the plates to simulate the base soil at); gain.cpp runs them and scores them.
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "soilsweep/analysis/diagnose.hpp"

namespace soilsweep::analysis::extend {

// One extended model: its spec, or alternatives (layer thicknesses) of which the one with the lowest
// RMSE of ln p on the matched plate becomes the extension (the held-out plate is run for that one).
struct Ext {
  std::string effect, extension;
  v1::SimSpec spec;
  std::vector<std::pair<std::string, v1::SimSpec>> candidates;
};

// What every builder reads.
struct Context {
  const fitting::diagnose::Diagnosis& d;
  const Target& target;                 // the matched (largest) plate
  const std::vector<SimSoil>& soils;
  const SimSoil& base_soil;             // the best match by L2
  const v1::SimSpec& base;              // its spec
  const std::vector<double>& plates;    // measured plate diameters, ascending
  const std::string& db_path;           // for messages
};

// What the builders produce.
struct Plan {
  std::vector<Ext> exts;
  // Convergence checks: effect -> the previous step's soil (particle_scale, container_effect).
  std::vector<std::pair<std::string, const SimSoil*>> convergence;
  std::vector<double> size_plates;  // plate_size_effect: plates to simulate the base soil at
  std::vector<std::string> notes;
};

// An Error ends the diagnosis (a soil the extension needs has no readable spec).
using Builder = std::function<Status(const Context&, Plan&)>;
struct BuilderRow {
  const char* effect;
  Builder build;
};
// Effect id -> builder, in the order the extensions are run and reported.
const std::vector<BuilderRow>& builders();

// printf of one number into a string (messages of the builders and the gain step).
std::string fmt(const char* f, double a);
const fitting::diagnose::Estimate* find_param(const fitting::diagnose::Effect& e, const std::string& name);
double evidence_number(const fitting::diagnose::Effect& e, const std::string& key);

}  // namespace soilsweep::analysis::extend
