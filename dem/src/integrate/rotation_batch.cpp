// See rotation_batch.hpp.
#include "rotation_batch.hpp"

#include "../contact/kernels.hpp"

namespace soilsweep::dem {

namespace {
[[gnu::always_inline]] inline void richardson_loop(RotationBatch& __restrict b, int n, double dt) {
  for (int c = 0; c < n; ++c) {
    const Quat q = richardson(Quat{b.qw[c], b.qx[c], b.qy[c], b.qz[c]}, V3{b.lx[c], b.ly[c], b.lz[c]},
                              V3{b.ix[c], b.iy[c], b.iz[c]}, dt);
    b.qw[c] = q.w;
    b.qx[c] = q.x;
    b.qy[c] = q.y;
    b.qz[c] = q.z;
  }
}
[[gnu::flatten]] SOILSWEEP_BATCH_TARGET void richardson_avx2(RotationBatch& __restrict b, int n, double dt) {
  richardson_loop(b, n, dt);
}
#if SOILSWEEP_HAVE_WIDE
[[gnu::flatten]] SOILSWEEP_WIDE_TARGET void richardson_wide(RotationBatch& __restrict b, int n, double dt) {
  richardson_loop(b, n, dt);
}
#endif
}  // namespace

void richardson_batch(RotationBatch& b, int n, double dt, bool wide) {
#if SOILSWEEP_HAVE_WIDE
  if (wide && batching_wide()) return richardson_wide(b, n, dt);
#endif
  (void)wide;
  richardson_avx2(b, n, dt);
}

bool rotation_batch_pays() { return batching_pays(); }

}  // namespace soilsweep::dem
