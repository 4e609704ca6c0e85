// The follower's kernels, included by follow_strands.cpp once per instruction set inside a
// namespace, after core/simd/lanes.inl. No include guard.

// Segment rotations of the kFloatLanes guides of a block from their current points (head
// coordinates, rows in the layout of the guide rest curves), written to the table.
void rotate_block(GuideBlock& b, const PointMatrix& guide_positions, const StrandSetData& gr,
                  const RotationTable& table) {
  const int n = b.n;
  const std::size_t segs = static_cast<std::size_t>(n - 1);
  float* px = b.pos.data();
  float* py = px + static_cast<std::size_t>(n) * kFloatLanes;
  float* pz = py + static_cast<std::size_t>(n) * kFloatLanes;
  float* out = b.rot.data();  // lane-minor here, copied to the guides' rows of the table at the end
  for (int l = 0; l < kFloatLanes; ++l) {
    const int g = b.guide[l] >= 0 ? b.guide[l] : b.guide[0];
    const int count = b.count[l];
    const std::uint32_t begin = gr.offsets[static_cast<std::size_t>(g)];
    for (int i = 0; i < n; ++i) {
      const std::uint32_t row =
          begin + static_cast<std::uint32_t>(std::clamp(i, 0, std::max(count - 1, 0)));
      const std::size_t at =
          static_cast<std::size_t>(i) * kFloatLanes + static_cast<std::size_t>(l);
      if (count == 0) {
        px[at] = py[at] = pz[at] = 0.0f;
        continue;
      }
      px[at] = guide_positions(row, 0);
      py[at] = guide_positions(row, 1);
      pz[at] = guide_positions(row, 2);
    }
  }
  // Carried frame: L_0 = rot(u_0 -> v_0), L_j = rot(v_{j-1} -> v_j) L_{j-1} rot(u_{j-1} -> u_j)^-1.
  const auto R = [&](const FloatVector& v, std::size_t r) {
    return load(v.data() + r * kFloatLanes);
  };
  const VF F[9] = {R(b.ft, 0), R(b.ft, 1), R(b.ft, 2), R(b.ft, 3), R(b.ft, 4),
                   R(b.ft, 5), R(b.ft, 6), R(b.ft, 7), R(b.ft, 8)};
  const VF zero = splat(0.0f), one = splat(1.0f);
  VF vx = zero, vy = zero, vz = one;
  VF qw = one, qx = zero, qy = zero, qz = zero;
  for (std::size_t j = 0; j < segs; ++j) {
    const VF hx = load(px + (j + 1) * kFloatLanes) - load(px + j * kFloatLanes);
    const VF hy = load(py + (j + 1) * kFloatLanes) - load(py + j * kFloatLanes);
    const VF hz = load(pz + (j + 1) * kFloatLanes) - load(pz + j * kFloatLanes);
    VF cx = F[0] * hx + F[1] * hy + F[2] * hz;
    VF cy = F[3] * hx + F[4] * hy + F[5] * hz;
    VF cz = F[6] * hx + F[7] * hy + F[8] * hz;
    const VF n2 = cx * cx + cy * cy + cz * cz;
    const auto ok = n2 > 1e-24f;
    const VF inv = 1.0f / vsqrt(vmax(n2, splat(1e-24f)));
    const VF ux = R(b.ul, 0 * segs + j), uy = R(b.ul, 1 * segs + j), uz = R(b.ul, 2 * segs + j);
    // From the rest direction at the root, else from the previous current direction; a
    // zero-length segment keeps that direction.
    const VF ax = j == 0 ? ux : vx, ay = j == 0 ? uy : vy, az = j == 0 ? uz : vz;
    cx = select(ok, cx * inv, ax);
    cy = select(ok, cy * inv, ay);
    cz = select(ok, cz * inv, az);
    const VF dot = ax * cx + ay * cy + az * cz;
    // Opposite directions: half a turn about an axis perpendicular to a.
    const auto use_x = vabs(ax) < 0.9f;
    const VF ox = select(use_x, zero, -az), oy = select(use_x, az, zero),
             oz = select(use_x, -ay, ax);
    const auto flip = (1.0f + dot) < 1e-6f;
    VF rw = select(flip, zero, 1.0f + dot);
    VF rx = select(flip, ox, ay * cz - az * cy);
    VF ry = select(flip, oy, az * cx - ax * cz);
    VF rz = select(flip, oz, ax * cy - ay * cx);
    if (j == 0) {
      const VF rn = 1.0f / vsqrt(vmax(rw * rw + rx * rx + ry * ry + rz * rz, splat(1e-30f)));
      qw = rw * rn;
      qx = rx * rn;
      qy = ry * rn;
      qz = rz * rn;
    } else {
      // (r L) c, normalised once: r need not be a unit quaternion before it.
      const VF aw = rw * qw - rx * qx - ry * qy - rz * qz;
      const VF a1 = rw * qx + rx * qw + ry * qz - rz * qy;
      const VF a2 = rw * qy - rx * qz + ry * qw + rz * qx;
      const VF a3 = rw * qz + rx * qy - ry * qx + rz * qw;
      const VF bw = R(b.ci, 0 * segs + j), bx = R(b.ci, 1 * segs + j), by = R(b.ci, 2 * segs + j),
               bz = R(b.ci, 3 * segs + j);
      qw = aw * bw - a1 * bx - a2 * by - a3 * bz;
      qx = aw * bx + a1 * bw + a2 * bz - a3 * by;
      qy = aw * by - a1 * bz + a2 * bw + a3 * bx;
      qz = aw * bz + a1 * by - a2 * bx + a3 * bw;
      const VF ln = 1.0f / vsqrt(vmax(qw * qw + qx * qx + qy * qy + qz * qz, splat(1e-30f)));
      qw *= ln;
      qx *= ln;
      qy *= ln;
      qz *= ln;
    }
    vx = cx;
    vy = cy;
    vz = cz;
    // w >= 0: the short way round.
    const VF sign = select(qw < 0.0f, splat(-1.0f), one);
    store(out + (0 * segs + j) * kFloatLanes, sign * qw);
    store(out + (1 * segs + j) * kFloatLanes, sign * qx);
    store(out + (2 * segs + j) * kFloatLanes, sign * qy);
    store(out + (3 * segs + j) * kFloatLanes, sign * qz);
  }
  for (int l = 0; l < kFloatLanes; ++l) {
    if (b.guide[l] < 0 || b.count[l] < 2) continue;
    const std::uint32_t g = static_cast<std::uint32_t>(b.guide[l]);
    const std::size_t used = static_cast<std::size_t>(b.count[l] - 1);
    for (int c = 0; c < 4; ++c) {
      float* to = table.at(g, c);
      const float* from =
          out + static_cast<std::size_t>(c) * segs * kFloatLanes + static_cast<std::size_t>(l);
      for (std::size_t j = 0; j < used; ++j) to[j] = from[j * kFloatLanes];
    }
  }
}

// follow_range's phases, each force-inlined into it: split for reading, while the strand loop
// stays one function with its weights, frame and carry in registers.

// A strand that is itself a guide: the guide's points, to the world.
[[gnu::always_inline]] inline void copy_guide_strand(const FollowContext& m, std::size_t s,
                                                     std::uint32_t n, float* o) {
  const std::uint32_t g = static_cast<std::uint32_t>(m.self[s]);
  const float* p =
      m.guide_positions->data() + 3 * static_cast<std::size_t>(m.guide_rest->offsets[g]);
  // The pose as locals (the stores to o could alias it); the same sums as transform_point.
  const float r00 = m.R(0, 0), r01 = m.R(0, 1), r02 = m.R(0, 2), r10 = m.R(1, 0), r11 = m.R(1, 1),
              r12 = m.R(1, 2), r20 = m.R(2, 0), r21 = m.R(2, 1), r22 = m.R(2, 2);
  const float tx = m.t.x(), ty = m.t.y(), tz = m.t.z();
  for (std::uint32_t k = 0; k < n; ++k) {
    const float x = p[3 * k], y = p[3 * k + 1], z = p[3 * k + 2];
    o[3 * k] = r00 * x + r01 * y + r02 * z + tx;
    o[3 * k + 1] = r10 * x + r11 * y + r12 * z + ty;
    o[3 * k + 2] = r20 * x + r21 * y + r22 * z + tz;
  }
}

// The rows of segment rotations (w, x, y, z) of strand s's four guides: the table's own rows
// for a guide of the strand's segment count, else, for another count, the guide segment at the
// same arc parameter, copied into that guide's part of `mapped` (4 components x cap each).
[[gnu::always_inline]] inline void neighbour_rotations(const FollowContext& m, std::size_t s,
                                                       std::uint32_t segs, std::size_t cap,
                                                       float* mapped, const float* (&q)[4][4]) {
  const std::uint32_t rows = padded(segs);
  const auto& nb = m.nb[s];
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t g = nb[static_cast<std::size_t>(i)];
    const std::uint32_t gs = m.guide_segments[g];
    if (gs == segs) {
      for (int c = 0; c < 4; ++c) q[i][c] = m.table.at(g, c);
      continue;
    }
    float* dst4 = mapped + static_cast<std::size_t>(i) * 4 * cap;
    for (std::uint32_t j = 0; j < rows; ++j) {
      float v[4] = {1, 0, 0, 0};
      if (gs > 0 && j < segs) {
        const double u = (static_cast<double>(j) + 0.5) / static_cast<double>(segs);
        const std::uint32_t jg =
            std::min<std::uint32_t>(gs - 1, static_cast<std::uint32_t>(u * gs));
        for (int c = 0; c < 4; ++c) v[c] = m.table.at(g, c)[jg];
      }
      for (int c = 0; c < 4; ++c) dst4[static_cast<std::size_t>(c) * cap + j] = v[c];
    }
    for (int c = 0; c < 4; ++c) q[i][c] = dst4 + static_cast<std::size_t>(c) * cap;
  }
}

// A strand's blend, read once per strand: its four guide weights and the frame taking its rest
// segments to head coordinates (with collisions) or straight to the world.
struct StrandBlend {
  float w0, w1, w2, w3;
  float F00, F01, F02, F10, F11, F12, F20, F21, F22;
};

// The row of kFloatLanes segments from segment j: the guides' quaternions blended with the
// strand's weights, applied to the rest segments (ex, ey, ez), then the frame; into (sx, sy, sz).
[[gnu::always_inline]] inline void blend_row(const StrandBlend& b, const float* const (&q)[4][4],
                                             const float* ex, const float* ey, const float* ez,
                                             std::uint32_t j, VF* sx, VF* sy, VF* sz) {
  const auto at = [&](const float* p) { return load(p + j); };
  const VF aw = at(q[0][0]), ax = at(q[0][1]), ay = at(q[0][2]), az = at(q[0][3]);
  const VF bw = at(q[1][0]), bx = at(q[1][1]), by = at(q[1][2]), bz = at(q[1][3]);
  const VF cw = at(q[2][0]), cx = at(q[2][1]), cy = at(q[2][2]), cz = at(q[2][3]);
  const VF dw = at(q[3][0]), dx = at(q[3][1]), dy = at(q[3][2]), dz = at(q[3][3]);
  // Signs aligned with the first guide's quaternion, so q and -q do not cancel. Stored
  // quaternions have w >= 0; two of them with w above cos(45 deg) (turns under 90 degrees)
  // are less than 180 degrees apart and cannot disagree, so the check is skipped then.
  VF sb = splat(b.w1), sc = splat(b.w2), sd = splat(b.w3);
  if (any((aw < 0.7072f) | (bw < 0.7072f) | (cw < 0.7072f) | (dw < 0.7072f))) {
    sb = select(aw * bw + ax * bx + ay * by + az * bz < 0.0f, -sb, sb);
    sc = select(aw * cw + ax * cx + ay * cy + az * cz < 0.0f, -sc, sc);
    sd = select(aw * dw + ax * dx + ay * dy + az * dz < 0.0f, -sd, sd);
  }
  const float w0 = b.w0;
  VF Qw = w0 * aw + sb * bw + sc * cw + sd * dw;
  VF Qx = w0 * ax + sb * bx + sc * cx + sd * dx;
  VF Qy = w0 * ay + sb * by + sc * cy + sd * dy;
  VF Qz = w0 * az + sb * bz + sc * cz + sd * dz;
  // Rotation by the blended quaternion without normalising it first:
  // e' = ((w^2 - u.u) e + 2 (u.e) u + 2 w (u x e)) / (w^2 + u.u).
  const VF n2 = Qw * Qw + Qx * Qx + Qy * Qy + Qz * Qz;
  const auto ok = n2 > 1e-12f;
  const VF inv = 1.0f / vmax(n2, splat(1e-12f));
  const VF Ex = at(ex), Ey = at(ey), Ez = at(ez);
  const VF a = select(ok, (Qw * Qw - Qx * Qx - Qy * Qy - Qz * Qz) * inv, splat(1.0f));
  const VF b2 = select(ok, 2.0f * inv, splat(0.0f));
  const VF ue = (Qx * Ex + Qy * Ey + Qz * Ez) * b2;
  const VF wb = Qw * b2;
  const VF rx = a * Ex + ue * Qx + wb * (Qy * Ez - Qz * Ey);
  const VF ry = a * Ey + ue * Qy + wb * (Qz * Ex - Qx * Ez);
  const VF rz = a * Ez + ue * Qz + wb * (Qx * Ey - Qy * Ex);
  *sx = b.F00 * rx + b.F01 * ry + b.F02 * rz;
  *sy = b.F10 * rx + b.F11 * ry + b.F12 * rz;
  *sz = b.F20 * rx + b.F21 * ry + b.F22 * rz;
}

// The first of a row's `valid` points (head coordinates) inside the body's margin, `valid`
// when none is: most rows are clear of the body and skip the point-by-point work.
// The lanes past `valid` hold the last valid point again (the rest segments are zero-padded), so
// they change nothing.
[[gnu::always_inline]] inline int first_inside_margin(const FieldLanes& field, VF px, VF py, VF pz,
                                                      float margin, int valid) {
  const MF near = may_touch_lanes(field, px, py, pz);
  if (!any(near)) return valid;
  VF d, gx, gy, gz;
  const MF hit = sample_distance_lanes(field, px, py, pz, near, &d, &gx, &gy, &gz) & (d < margin);
  return std::min(first_lane(hit, valid), valid);
}

// The point on the sphere of radius L around the parent q0 that satisfies the margin in the
// field's linear model at q (unit normal u; q lies `push` metres below the margin's plane), as
// project_onto_margin (collider_lanes.inl) computes it for lanes.
[[gnu::always_inline]] inline void project_point_onto_margin(const float* q0, float L, float ux,
                                                             float uy, float uz, float push,
                                                             float* q) {
  const float ex = q[0] - q0[0], ey = q[1] - q0[1], ez = q[2] - q0[2];
  const float en = ex * ux + ey * uy + ez * uz;
  const float h = std::min(en + push, L);
  const float tx = ex - en * ux, ty = ey - en * uy, tz = ez - en * uz;
  const float t2 = tx * tx + ty * ty + tz * tz;
  if (!(t2 > 1e-20f)) {
    q[0] = q0[0] + L * ux;
    q[1] = q0[1] + L * uy;
    q[2] = q0[2] + L * uz;
    return;
  }
  const float st = std::sqrt(std::max(L * L - h * h, 0.0f)) / std::sqrt(t2);
  q[0] = q0[0] + h * ux + st * tx;
  q[1] = q0[1] + h * uy + st * ty;
  q[2] = q0[2] + h * uz + st * tz;
}

// The row's points from `first` to `valid`, point by point from the last one placed (q0, its
// x, y, z; updated): a point inside the margin is moved on its segment's sphere around the
// point before it onto the margin's plane (exact length, out of the body in the field's linear
// model); a second round catches what the curvature of the field left inside. Written to dst in
// world coordinates.
[[gnu::always_inline]] inline void place_near_body(const FollowContext& m, VF sx, VF sy, VF sz,
                                                   int first, int valid, float* dst, float* q0) {
  const BodyCollider& body = *m.body;
  const geom::ScalarGrid& grid = body.distance;
  const float margin = m.margin;
  for (int k = first; k < valid; ++k) {
    const float hx = sx[k], hy = sy[k], hz = sz[k];
    float q[3] = {q0[0] + hx, q0[1] + hy, q0[2] + hz};
    for (int round = 0; round < 2; ++round) {
      float d, gx, gy, gz;
      if (!may_touch(body, q[0], q[1], q[2], margin) ||
          !sample_distance(grid, q[0], q[1], q[2], &d, &gx, &gy, &gz) || d >= margin)
        break;
      const float gn = std::sqrt(gx * gx + gy * gy + gz * gz);
      if (!(gn > 1e-12f)) break;
      const float L = std::sqrt(hx * hx + hy * hy + hz * hz);
      project_point_onto_margin(q0, L, gx / gn, gy / gn, gz / gn, (margin - d) / gn, q);
    }
    q0[0] = q[0];
    q0[1] = q[1];
    q0[2] = q[2];
    const Vec3 p = anim::transform_point(m.R, m.t, Vec3(q[0], q[1], q[2]));
    dst[3 * k] = p.x();
    dst[3 * k + 1] = p.y();
    dst[3 * k + 2] = p.z();
  }
}

// Strand s (n > 0 points, not a guide itself) from its root, blended from its guides' segment
// rotations, into o in world coordinates; `mapped` is scratch for neighbour_rotations.
[[gnu::always_inline]] inline void follow_strand(const FollowContext& m, const FieldLanes& field,
                                                 std::size_t s, std::uint32_t n, std::size_t cap,
                                                 float* mapped, float* o) {
  const StrandSetData& rest = *m.rest;
  const Mat3& R = m.R;
  const Vec3& t = m.t;
  const BodyCollider* body = m.body;
  const geom::ScalarGrid* grid = body ? &body->distance : nullptr;
  const float margin = m.margin;
  const Vec3 root = m.roots_world->row(static_cast<Eigen::Index>(s)).transpose();
  o[0] = root.x();
  o[1] = root.y();
  o[2] = root.z();
  const std::uint32_t segs = n - 1;
  if (segs == 0) return;
  const float* q[4][4];
  neighbour_rotations(m, s, segs, cap, mapped, q);
  const float* ex = m.ex + m.seg_offset[s];
  const float* ey = m.ey + m.seg_offset[s];
  const float* ez = m.ez + m.seg_offset[s];
  const auto& w = m.weight[s];
  const Mat3& F = grid ? m.frame[s] : m.world_frame[s];  // to head or straight to world
  const StrandBlend blend{w[0],    w[1],    w[2],    w[3],    F(0, 0), F(0, 1), F(0, 2),
                          F(1, 0), F(1, 1), F(1, 2), F(2, 0), F(2, 1), F(2, 2)};
  // The head pose as locals: the row stores could alias the context's matrix, which would then
  // be reloaded for every row.
  const StrandBlend W{0,       0,       0,       0,       R(0, 0), R(0, 1), R(0, 2),
                      R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)};
  const float tx = t.x(), ty = t.y(), tz = t.z();
  // The carry: the last point placed, in the world, or in head coordinates with collisions.
  const Vec3 start = grid ? Vec3(rest.root(s)) : root;
  VF cx0 = splat(start.x()), cy0 = splat(start.y()), cz0 = splat(start.z());
  // Rows of kFloatLanes segments; the padding past the last segment is read, never written.
  for (std::uint32_t j = 0; j < segs; j += kFloatLanes) {
    VF sx, sy, sz;
    blend_row(blend, q, ex, ey, ez, j, &sx, &sy, &sz);
    // Points from the root on: prefix sums of the segments within the row, plus the carry.
    const VF px = prefix_sum(sx) + cx0, py = prefix_sum(sy) + cy0, pz = prefix_sum(sz) + cz0;
    float* dst = o + 3 * (j + 1);
    const int valid = static_cast<int>(std::min<std::uint32_t>(kFloatLanes, segs - j));
    if (!grid) {
      cx0 = broadcast_last(px);
      cy0 = broadcast_last(py);
      cz0 = broadcast_last(pz);
      store_row(dst, px, py, pz, valid);
      continue;
    }
    // Head coordinates, so the body's distance field can be read. Rows clear of the body (most
    // of them) go to the world at once; otherwise the points before the first one inside the
    // margin do, and the rest of the row is resolved point by point.
    const int first = first_inside_margin(field, px, py, pz, margin, valid);
    if (first > 0) {
      const VF wx = W.F00 * px + W.F01 * py + W.F02 * pz + tx;
      const VF wy = W.F10 * px + W.F11 * py + W.F12 * pz + ty;
      const VF wz = W.F20 * px + W.F21 * py + W.F22 * pz + tz;
      store_row(dst, wx, wy, wz, first);
    }
    if (first == valid) {
      cx0 = broadcast_last(px);
      cy0 = broadcast_last(py);
      cz0 = broadcast_last(pz);
      continue;
    }
    float q0[3] = {first > 0 ? px[first - 1] : cx0[0], first > 0 ? py[first - 1] : cy0[0],
                   first > 0 ? pz[first - 1] : cz0[0]};
    place_near_body(m, sx, sy, sz, first, valid, dst, q0);
    cx0 = splat(q0[0]);
    cy0 = splat(q0[1]);
    cz0 = splat(q0[2]);
  }
}

// Strands [begin_strand, end_strand) in world coordinates into m.dst.
void follow_range(const FollowContext& m, std::size_t begin_strand, std::size_t end_strand) {
  const StrandSetData& rest = *m.rest;
  const std::size_t cap = padded(m.max_segments);
  // Per thread, kept between calls: no allocation per range of strands.
  thread_local FloatVector scratch;
  if (scratch.size() < 16 * cap) scratch.resize(16 * cap);
  float* mapped = scratch.data();  // 4 guides x 4 components x cap, for guides of other lengths
  const FieldLanes field = m.body ? field_lanes(*m.body, m.margin) : FieldLanes{};
  for (std::size_t s = begin_strand; s < end_strand; ++s) {
    const std::uint32_t begin = rest.offsets[s];
    const std::uint32_t n = rest.strand_size(s);
    if (n == 0) continue;
    float* o = m.dst + 3 * static_cast<std::size_t>(begin);
    if (m.self[s] >= 0)
      copy_guide_strand(m, s, n, o);
    else
      follow_strand(m, field, s, n, cap, mapped, o);
  }
}
