#pragma once
// The clumps' Richardson rotation of a block of bodies as one loop over arrays (World::body_pass):
// the same arithmetic as richardson() (vecmath.hpp), operation by operation, which the compiler
// vectorises across bodies (4 per AVX2 operation, 8 in the AVX-512 tier; the rotation's 4 square roots and 4 divisions per
// body are a latency chain that one body at a time leaves the core waiting on). No FMA contraction
// (see contact/kernels.hpp): the same bits as the scalar richardson().
#include "soilsweep/dem/vecmath.hpp"

namespace soilsweep::dem {

inline constexpr int kRotationBatch = 32;
struct RotationBatch {
  int body[kRotationBatch];
  double qw[kRotationBatch], qx[kRotationBatch], qy[kRotationBatch], qz[kRotationBatch];  // in: q, out: new q
  double lx[kRotationBatch], ly[kRotationBatch], lz[kRotationBatch];                      // world angular momentum
  double ix[kRotationBatch], iy[kRotationBatch], iz[kRotationBatch];                      // inverse principal inertia
};

// q <- richardson(q, L, Ibi, dt) for the first n entries; wide: in the AVX-512 tier where the CPU has it
// (8 bodies per operation; the same bits).
void richardson_batch(RotationBatch& b, int n, double dt, bool wide);
// Whether richardson_batch is vectorised here (an AVX2 CPU or a build for one; as batching_pays()).
bool rotation_batch_pays();

}  // namespace soilsweep::dem
