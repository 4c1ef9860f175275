// See rotation_batch.hpp.
#include "rotation_batch.hpp"

#include "../contact/kernels.hpp"

namespace soilsweep::dem {

[[gnu::flatten]] SOILSWEEP_BATCH_TARGET void richardson_batch(RotationBatch& __restrict b, int n, double dt) {
  for (int c = 0; c < n; ++c) {
    const Quat q = richardson(Quat{b.qw[c], b.qx[c], b.qy[c], b.qz[c]}, V3{b.lx[c], b.ly[c], b.lz[c]},
                              V3{b.ix[c], b.iy[c], b.iz[c]}, dt);
    b.qw[c] = q.w;
    b.qx[c] = q.x;
    b.qy[c] = q.y;
    b.qz[c] = q.z;
  }
}

bool rotation_batch_pays() { return batching_pays(); }

}  // namespace soilsweep::dem
