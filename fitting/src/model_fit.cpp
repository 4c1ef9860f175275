// Generic fit result helpers and AIC/BIC model comparison.
#include "soilsweep/fitting/model_fit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace soilsweep::fitting {

const Param* ModelFit::find(const std::string& name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

double ModelFit::value(const std::string& name) const {
  const Param* p = find(name);
  if (!p) throw std::out_of_range("fit '" + model + "' has no parameter '" + name + "'");
  return p->value;
}

ModelComparison compare_models(const std::vector<ModelFit>& fits) {
  ModelComparison cmp;
  int points = -1;
  for (const auto& f : fits) {
    if (!f.ok) continue;
    if (points < 0) points = f.points;
    if (f.points != points) continue;
    cmp.ranks.push_back({f.model, f.aic, f.bic, 0, 0, 0});
  }
  if (cmp.ranks.empty()) return cmp;
  double best_aic = cmp.ranks[0].aic, best_bic = cmp.ranks[0].bic;
  for (const auto& r : cmp.ranks) {
    best_aic = std::min(best_aic, r.aic);
    best_bic = std::min(best_bic, r.bic);
  }
  double wsum = 0;
  for (auto& r : cmp.ranks) {
    r.delta_aic = r.aic - best_aic;
    r.delta_bic = r.bic - best_bic;
    r.aic_weight = std::exp(-0.5 * r.delta_aic);
    wsum += r.aic_weight;
  }
  for (auto& r : cmp.ranks) r.aic_weight /= wsum;
  std::stable_sort(cmp.ranks.begin(), cmp.ranks.end(),
                   [](const ModelRank& a, const ModelRank& b) { return a.aic < b.aic; });
  cmp.best_aic = cmp.ranks.front().model;
  cmp.best_bic = std::min_element(cmp.ranks.begin(), cmp.ranks.end(), [](const ModelRank& a,
                                  const ModelRank& b) { return a.bic < b.bic; })->model;
  return cmp;
}

}  // namespace soilsweep::fitting
