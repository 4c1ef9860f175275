#pragma once
// Detectors of the diagnosis, one function per effect family (not part of fitting's face).
#include <string>
#include <vector>

#include "soilsweep/fitting/diagnose.hpp"

namespace soilsweep::fitting::diagnose::detail {

// Summed BIC of every candidate shape over all trials (+inf where a trial's fit failed).
struct ShapeTable {
  std::vector<ShapeSpec> specs;
  std::vector<double> bic;
  size_t best = 0;
};
ShapeTable shape_table(const std::vector<TrialAnalysis>& trials);

Effect detect_seating_offset(const Diagnosis& d, const ShapeTable& t, const Options& opt);
Effect detect_layered_bed(const Diagnosis& d, const ShapeTable& t, const Options& opt);
Effect detect_depth_gradient(const Diagnosis& d, const ShapeTable& t, const Options& opt);
Effect detect_plate_size(Diagnosis& d, const Options& opt);
Effect detect_unload_reload(Diagnosis& d, const Options& opt);
Effect detect_outliers(const Diagnosis& d, const Options& opt);
Effect not_evaluable(const std::string& id, const std::string& needs);

using diagnose::plate_sizes;  // (public: diagnose.hpp)

}  // namespace soilsweep::fitting::diagnose::detail
