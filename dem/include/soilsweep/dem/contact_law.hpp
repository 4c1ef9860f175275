#pragma once
// The contact laws, picked once per force loop by a template parameter (no virtual call per
// contact). Each law is a composition of compile-time slots, one small header per sub-model in
// soilsweep/dem/contact/ (docs/DESIGN.md "dem/"):
//   params.hpp       the material-pair parameters        state.hpp       what the slots hand on
//   normal_hertz.hpp Hertz normal force                  normal_eepa.hpp EEPA hysteresis, every case
//   normal_eepa15.hpp the paper's EEPA family, branch-free (the batched kernels)
//   damping.hpp      normal damping forms                tangential.hpp  tangential stiffness, damping, spring
//   coulomb.hpp      Coulomb limits                      cohesion.hpp    pull-off force, surface energy
//   rolling.hpp      rolling friction                    model.hpp       the composition and the laws
// Formulas: PHYSICS.md 3 (EEPA), 4 (tangential), 5 (rolling), 6 (Hertz-Mindlin).
#include <type_traits>

#include "soilsweep/dem/config.hpp"
#include "soilsweep/dem/contact/model.hpp"
#include "soilsweep/dem/contact/params.hpp"
#include "soilsweep/dem/contact/rolling.hpp"
#include "soilsweep/dem/contact/state.hpp"

namespace soilsweep::dem {

// The law of a ContactLaw setting in the unbatched loops (every option; pair_forces, wall_forces).
template <ContactLaw L>
using LawOf = std::conditional_t<L == ContactLaw::Eepa, contact::EepaLaw, contact::HertzMindlinLaw>;

// History slots per contact: tangential spring xi[3]; EEPA adds Dp (= delta_p^n) and delta_prev.
template <ContactLaw L>
constexpr int history_size() {
  return LawOf<L>::history;
}

// Force on i (F on j is -F). Updates the history h (history_size<L>() doubles). Returns |F_n|
// (elastic/plastic + damping, including f0) for the rolling torque.
template <ContactLaw L>
inline double contact_force(const PairParams& p, double* h, const ContactGeom& g, double dt, V3& F) {
  return LawOf<L>::force(p, h, g, dt, F);
}

}  // namespace soilsweep::dem
