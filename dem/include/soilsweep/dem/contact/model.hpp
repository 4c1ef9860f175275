#pragma once
// A contact law as the composition of its compile-time slots (docs/DESIGN.md "dem/"; LAMMPS's
// GRANULAR package has the same split into sub-models, chosen at run time there): normal model N,
// normal damping D, tangential stiffness T, tangential damping TD, Coulomb limit C, cohesion A.
// No virtual call and no branch per contact unless a slot itself is a *OfParams chooser.
#include <cmath>

#include "soilsweep/dem/contact/cohesion.hpp"
#include "soilsweep/dem/contact/coulomb.hpp"
#include "soilsweep/dem/contact/damping.hpp"
#include "soilsweep/dem/contact/normal_eepa.hpp"
#include "soilsweep/dem/contact/normal_eepa15.hpp"
#include "soilsweep/dem/contact/normal_hertz.hpp"
#include "soilsweep/dem/contact/tangential.hpp"

namespace soilsweep::dem::contact {

template <class N, class D, class T, class TD, class C, class A>
struct ContactModel {
  static constexpr int history = kTangentialHistory + N::history;  // doubles per contact
  // Force on i (F on j is -F). Updates the history h. Returns |F_n| (elastic/plastic + damping,
  // including f0) for the rolling torque.
  static double force(const PairParams& p, double* h, const ContactGeom& g, double dt, V3& F) {
    const double vn = dot(g.vrel, g.n);
    const V3 vt = g.vrel - vn * g.n;
    const NormalState s = N::force(p, h, g);
    const double cn = D::cn(p, g, s);
    const double fn = A::total(p, s.f) - cn * vn;
    const double kt = T::template kt<N>(p, g, s);
    const double ct = TD::ct(p, g, kt, cn);
    tangential_and_total(p, h, g, vt, kt, ct, fn, C::limit(p, fn), dt, F);
    return std::abs(fn);
  }
};

// The laws. Hertz-Mindlin (PHYSICS.md 6).
using HertzMindlinLaw =
    ContactModel<HertzNormal, HmStiffnessDamping, MindlinStiffness, ScaledNormalDamping, TotalNormalLimit, NoCohesion>;
// EEPA, every case: damping, tangential stiffness and Coulomb limit as the pair parameters name them.
using EepaLaw = ContactModel<EepaNormal, DampingOfParams, StiffnessOfParams, StiffnessDamping, CoulombOfParams, PullOffForce>;
// The paper's EEPA family with its damping, stiffness and limit fixed: one batched kernel each.
template <class D, class T, class C>
using Eepa15Law = ContactModel<Eepa15Normal, D, T, StiffnessDamping, C, PullOffForce>;

}  // namespace soilsweep::dem::contact
