#pragma once
// The batched force loop's contact-law kernels (dem/src/contact/kernels.cpp): a registry of
// compile-time slot combinations, each a vectorised loop over a ContactBatch (docs/DESIGN.md "dem/").
#include "soilsweep/dem/contact_law.hpp"
#include "soilsweep/dem/world.hpp"

namespace soilsweep::dem {

// Phase (2) of pair_forces_batched: the contact law of n batched entries, one independent iteration
// each, which the compiler vectorises (-fopt-info-vec reports "loop vectorized" for this loop).
// On x86-64 the batched loop is compiled for AVX2 (4 doubles per operation; FMA is a separate target
// flag and stays off, so no multiply-add is contracted: the same bits as the unbatched loop), with a
// wide tier for AVX-512 below, and runs where the CPU has it (batching pays only with 4 lanes: with SSE2's 2 the gather and scatter phases
// cost more than the vector arithmetic saves, and the unbatched loop is used).
#if defined(__x86_64__) && !defined(__AVX2__)
#define SOILSWEEP_BATCH_TARGET [[gnu::target("avx2")]]
#else
#define SOILSWEEP_BATCH_TARGET
#endif
// The kernels' wide tier: the same loop for AVX-512 (8 doubles per operation), chosen at run time on a
// CPU that has it (batching_wide()). AVX-512F has its own multiply-add instructions, so this tier alone
// could contract a*b + c; its files are compiled with -ffp-contract=off (dem/CMakeLists.txt)
// so that it computes what the AVX2 tier and the unbatched loop compute, bit for bit (BatchedForces
// tests compare all three).
#if defined(__x86_64__)
#define SOILSWEEP_WIDE_TARGET [[gnu::target("avx512f,avx512dq,avx512bw,avx512vl,prefer-vector-width=512")]]
#define SOILSWEEP_HAVE_WIDE 1
#else
#define SOILSWEEP_HAVE_WIDE 0
#endif

// The kernel for a law and its pair parameters, or nullptr where the registry has none (EEPA with
// n != 1.5, surface energy or a user k1: the unbatched loop, which has every case).
// wide: the AVX-512 tier (only where batching_wide() is true).
ContactLawsFn batched_kernel(ContactLaw law, const PairParams& p, bool wide);
// Whether the batched loop runs here: an AVX2 CPU (or a build for one).
bool batching_pays();
// Whether this CPU runs the AVX-512 tier (AVX-512 F, DQ, BW and VL): the kernels, the batched loop's
// distance phase (forces.cpp) and the clumps' batched rotation.
bool batching_wide();

}  // namespace soilsweep::dem
