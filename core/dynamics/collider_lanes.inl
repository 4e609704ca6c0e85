// Lane versions of the body collider's inline sampling (body_collider.hpp), shared by the
// follower's and the guide simulator's kernels; included after core/simd/lanes.inl, once per
// instruction set. No include guard.

// What the lane lookups read of a collider, copied once per pass into a local: the kernels
// store floats to memory between lookups, and the collider's own fields could alias them, so
// read in place they would be reloaded and recomputed for every row.
struct FieldLanes {
  float ox = 0, oy = 0, oz = 0;  // grid origin
  float inv = 0, half_inv = 0;   // 1 / spacing, 0.5 / spacing
  float mx = 0, my = 0, mz = 0;  // last node index per axis, as floats
  int nx = 0, ny = 0, nz = 0;
  const float* values = nullptr;
  const std::uint8_t* bounds = nullptr;  // padded_bounds_q; null: no block table
  int bnx = 0, bny = 0, bnz = 0;         // blocks per axis, without the border
  // Blocks of a byte below this may come within the margin: q kBoundStep is at most the block's
  // bound, so every block with a bound below the margin is below ceil(margin / kBoundStep); one
  // more step absorbs the rounding of the division (a block too many is only sampled).
  int q_margin = 1;
};

// `margin`: metres, the margin the kernel will test against (may_touch_lanes).
inline FieldLanes field_lanes(const BodyCollider& c, float margin) {
  const geom::ScalarGrid& g = c.distance;
  FieldLanes f;
  f.ox = g.origin.x();
  f.oy = g.origin.y();
  f.oz = g.origin.z();
  f.inv = 1.0f / g.spacing;
  f.half_inv = 0.5f / g.spacing;
  f.mx = static_cast<float>(g.nx - 1);
  f.my = static_cast<float>(g.ny - 1);
  f.mz = static_cast<float>(g.nz - 1);
  f.nx = g.nx;
  f.ny = g.ny;
  f.nz = g.nz;
  f.values = g.values.get();
  f.bounds = c.padded_bounds_q.empty() ? nullptr : c.padded_bounds_q.data();
  f.bnx = c.bounds_nx;
  f.bny = c.bounds_ny;
  f.bnz = c.bounds_nz;
  f.q_margin = static_cast<int>(std::min(std::ceil(margin / BodyCollider::kBoundStep), 1e6f)) + 1;
  return f;
}

// The bytes at p[idx] of every lane (in the low byte of its int; the three bytes above hold
// the next ones, which is why the table has 3 bytes of padding).
[[gnu::always_inline]] inline MF gather_bytes(const std::uint8_t* p, MF idx) {
#if SS_SIMD_BYTES == 32
  return reinterpret_cast<MF>(
      _mm256_i32gather_epi32(reinterpret_cast<const int*>(p), reinterpret_cast<__m256i>(idx), 1));
#else
  MF r;
  for (int l = 0; l < kFloatLanes; ++l) r[l] = p[idx[l]];
  return r;
#endif
}

// Block index along one axis in the padded table, from the coordinate in blocks: truncation as
// static_cast<int> does; a NaN or a value beyond int's range becomes INT_MIN, which lands in the
// border as any value left of the box does.
[[gnu::always_inline]] inline MF padded_block(VF u, int n) {
  const MF i = __builtin_convertvector(u, MF);
  return select(i < -1, MF{} - 1, select(i > n, MF{} + n, i)) + 1;
}

// Per lane: whether its point may lie within the margin of field_lanes of the body. Every point
// may_touch accepts is accepted, and a few more just outside the grid's box or left of it (those
// the trilinear lookup then finds outside the box): the block index is clamped into the border of
// +infinity blocks instead of testing the box, which is half the work of the lookup.
[[gnu::always_inline]] inline MF may_touch_lanes(const FieldLanes& f, VF x, VF y, VF z) {
  if (!f.bounds) {
    const VF u = (x - f.ox) * f.inv, v = (y - f.oy) * f.inv, w = (z - f.oz) * f.inv;
    return (u >= 0.0f) & (u <= f.mx) & (v >= 0.0f) & (v <= f.my) & (w >= 0.0f) & (w <= f.mz);
  }
  const MF i = padded_block((x - f.ox) * f.half_inv, f.bnx);
  const MF j = padded_block((y - f.oy) * f.half_inv, f.bny);
  const MF k = padded_block((z - f.oz) * f.half_inv, f.bnz);
  const MF at = i + (f.bnx + 2) * (j + (f.bny + 2) * k);
  return (gather_bytes(f.bounds, at) & 0xFF) < f.q_margin;
}

// Trilinear value and gradient (as sample_distance, with the same rounding) at the lanes of
// `want` that lie in the grid's box, which are the lanes returned; the other lanes of *d are
// +infinity and of the gradient 0.
[[gnu::always_inline]] inline MF sample_distance_lanes(const FieldLanes& f, VF x, VF y, VF z,
                                                       MF want, VF* d, VF* gx, VF* gy, VF* gz) {
  const float inv = f.inv;
  const VF u = (x - f.ox) * inv, v = (y - f.oy) * inv, w = (z - f.oz) * inv;
  const MF in =
      want & (u >= 0.0f) & (u <= f.mx) & (v >= 0.0f) & (v <= f.my) & (w >= 0.0f) & (w <= f.mz);
  const VF zero = splat(0.0f);
  const VF uu = select(in, u, zero), vv = select(in, v, zero), ww = select(in, w, zero);
  MF i = __builtin_convertvector(uu, MF), j = __builtin_convertvector(vv, MF),
     k = __builtin_convertvector(ww, MF);
  i = select(i > f.nx - 2, MF{} + (f.nx - 2), i);
  j = select(j > f.ny - 2, MF{} + (f.ny - 2), j);
  k = select(k > f.nz - 2, MF{} + (f.nz - 2), k);
  const VF fx = uu - __builtin_convertvector(i, VF), fy = vv - __builtin_convertvector(j, VF),
           fz = ww - __builtin_convertvector(k, VF);
  const int sy = f.nx, sz = f.nx * f.ny;
  const MF at = select(in, i + sy * j + sz * k, MF{} + 0);
  const float* p = f.values;
  const VF v000 = gather(p, at), v100 = gather(p + 1, at), v010 = gather(p + sy, at),
           v110 = gather(p + sy + 1, at), v001 = gather(p + sz, at), v101 = gather(p + sz + 1, at),
           v011 = gather(p + sz + sy, at), v111 = gather(p + sz + sy + 1, at);
  const VF c00 = v000 + fx * (v100 - v000), c10 = v010 + fx * (v110 - v010);
  const VF c01 = v001 + fx * (v101 - v001), c11 = v011 + fx * (v111 - v011);
  const VF c0 = c00 + fy * (c10 - c00), c1 = c01 + fy * (c11 - c01);
  *d = select(in, c0 + fz * (c1 - c0), splat(std::numeric_limits<float>::infinity()));
  const VF dx00 = v100 - v000, dx10 = v110 - v010, dx01 = v101 - v001, dx11 = v111 - v011;
  const VF dx0 = dx00 + fy * (dx10 - dx00), dx1 = dx01 + fy * (dx11 - dx01);
  *gx = select(in, (dx0 + fz * (dx1 - dx0)) * inv, zero);
  *gy = select(in, ((c10 - c00) + fz * ((c11 - c01) - (c10 - c00))) * inv, zero);
  *gz = select(in, (c1 - c0) * inv, zero);
  return in;
}

// Distance from each lane's point to the box [lo, hi] (0 inside), as
// (q - q.cwiseMax(lo).cwiseMin(hi)).norm() computes it.
inline VF box_distance_lanes(VF x, VF y, VF z, const Eigen::Vector3f& lo,
                             const Eigen::Vector3f& hi) {
  const VF dx = x - vmin(vmax(x, splat(lo.x())), splat(hi.x()));
  const VF dy = y - vmin(vmax(y, splat(lo.y())), splat(hi.y()));
  const VF dz = z - vmin(vmax(z, splat(lo.z())), splat(hi.z()));
  return vsqrt(dx * dx + dy * dy + dz * dz);
}

// The point N on the sphere of radius L around the parent P that satisfies the margin in the
// field's linear model at Q: unit normal (ux, uy, uz), and Q lies `push` (metres) below the
// margin's plane, so n.(N - P) must reach h = n.(Q - P) + push. N keeps Q's direction along the
// surface and the segment length exactly; a parent too deep to reach the plane (h > L) gets the
// segment straight out along n, as does a segment with no tangential part.
inline void project_onto_margin(VF Px, VF Py, VF Pz, VF Qx, VF Qy, VF Qz, VF L, VF ux, VF uy, VF uz,
                                VF push, VF* Nx, VF* Ny, VF* Nz) {
  const VF ex = Qx - Px, ey = Qy - Py, ez = Qz - Pz;
  const VF en = ex * ux + ey * uy + ez * uz;
  const VF h = vmin(en + push, L);
  const VF tx = ex - en * ux, ty = ey - en * uy, tz = ez - en * uz;
  const VF t2 = tx * tx + ty * ty + tz * tz;
  const MF slide = t2 > 1e-20f;
  const VF s = vsqrt(vmax(L * L - h * h, splat(0.0f))) / vsqrt(vmax(t2, splat(1e-20f)));
  const VF hn = select(slide, h, L);
  const VF st = select(slide, s, splat(0.0f));
  *Nx = Px + hn * ux + st * tx;
  *Ny = Py + hn * uy + st * ty;
  *Nz = Pz + hn * uz + st * tz;
}

// The first lane set in m, `none` when no lane is.
inline int first_lane(MF m, int none) {
#if SS_SIMD_BYTES == 32
  const int bits = _mm256_movemask_ps(reinterpret_cast<__m256>(m));
#else
  const int bits = _mm_movemask_ps(reinterpret_cast<__m128>(m));
#endif
  return bits ? __builtin_ctz(static_cast<unsigned>(bits)) : none;
}
