#pragma once
// The batched force loop's contact-law kernels (dem/src/contact/kernels.cpp): a registry of
// compile-time slot combinations, each a vectorised loop over a ContactBatch (docs/DESIGN.md "dem/").
#include "soilsweep/dem/contact_law.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {

// Phase (2) of pair_forces_batched: the contact law of n batched entries, one independent iteration
// each, which the compiler vectorises (-fopt-info-vec reports "loop vectorized" for this loop).
// On x86-64 the batched loop is compiled for AVX2 (4 doubles per operation; FMA is a separate target
// flag and stays off, so no multiply-add is contracted: the same bits as the unbatched loop) and runs
// where the CPU has it (batching pays only with 4 lanes: with SSE2's 2 the gather and scatter phases
// cost more than the vector arithmetic saves, and the unbatched loop is used).
#if defined(__x86_64__) && !defined(__AVX2__)
#define SOILSWEEP_BATCH_TARGET [[gnu::target("avx2")]]
#else
#define SOILSWEEP_BATCH_TARGET
#endif

// The kernel for a law and its pair parameters, or nullptr where the registry has none (EEPA with
// n != 1.5, surface energy or a user k1: the unbatched loop, which has every case).
ContactLawsFn batched_kernel(ContactLaw law, const PairParams& p);
// Whether the batched loop runs here: an AVX2 CPU (or a build for one).
bool batching_pays();

}  // namespace soilsweep::dem
