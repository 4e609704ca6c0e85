// The guide simulator's kernels for one block of kFloatLanes guides, included by guide_dynamics.cpp
// once per instruction set inside a namespace, after core/simd/lanes.inl. No include guard.

// Row i of a field: the block's lanes at point i.
inline VF get(Block& b, int field, int i) {
  return load(b.f(field) + i * kFloatLanes);
}
inline void put(Block& b, int field, int i, VF v) {
  store(b.f(field) + i * kFloatLanes, v);
}

// 1. prediction and global shape, 2. local shape and follow-the-leader, root to tip.
void predict_and_constrain(Block& b, const Substep& s, const Constants& c) {
  const int n = b.n;
  const float* R = s.R;
  const VF zero = splat(0.0f);
  for (int i = 0; i < n; ++i) {
    const VF x0 = get(b, kX, i), y0 = get(b, kY, i), z0 = get(b, kZ, i);
    put(b, kOX, i, x0);
    put(b, kOY, i, y0);
    put(b, kOZ, i, z0);
    const VF BX = R[0] * x0 + R[1] * y0 + R[2] * z0 + s.T[0];
    const VF BY = R[3] * x0 + R[4] * y0 + R[5] * z0 + s.T[1];
    const VF BZ = R[6] * x0 + R[7] * y0 + R[8] * z0 + s.T[2];
    put(b, kBX, i, BX);
    put(b, kBY, i, BY);
    put(b, kBZ, i, BZ);
    const VF VX = get(b, kWX, i), VY = get(b, kWY, i), VZ = get(b, kWZ, i);
    // The step of the substep, clamped to max_speed dt (the clamp on the velocity alone would
    // let a strong force move a point arbitrarily far within one substep).
    VF sx = c.carry * (R[0] * VX + R[1] * VY + R[2] * VZ) + s.G[0];
    VF sy = c.carry * (R[3] * VX + R[4] * VY + R[5] * VZ) + s.G[1];
    VF sz = c.carry * (R[6] * VX + R[7] * VY + R[8] * VZ) + s.G[2];
    const VF s2 = sx * sx + sy * sy + sz * sz;
    const VF limit = select(s2 > c.max_step * c.max_step,
                            c.max_step / vsqrt(vmax(s2, splat(1e-30f))), splat(1.0f));
    VF px = BX + sx * limit, py = BY + sy * limit, pz = BZ + sz * limit;
    const VF kg = get(b, kKG, i);
    const VF rx = get(b, kRX, i), ry = get(b, kRY, i), rz = get(b, kRZ, i);
    px += kg * (rx - px);
    py += kg * (ry - py);
    pz += kg * (rz - pz);
    const auto pinned = get(b, kFixed, i) != 0.0f;
    put(b, kX, i, select(pinned, rx, px));
    put(b, kY, i, select(pinned, ry, py));
    put(b, kZ, i, select(pinned, rz, pz));
    put(b, kDX, i, zero);
    put(b, kDY, i, zero);
    put(b, kDZ, i, zero);
  }
  // Rest (a) and current (c) direction of the last segment of non-zero length. Before the first
  // segment both are the same vector: the first segment's target is its rest direction.
  VF ax = zero, ay = splat(1.0f), az = zero;
  VF cx = ax, cy = ay, cz = az;
  VF Px = get(b, kX, 0), Py = get(b, kY, 0), Pz = get(b, kZ, 0);
  for (int i = 1; i < n; ++i) {
    const VF Ox = get(b, kX, i), Oy = get(b, kY, i), Oz = get(b, kZ, i);
    // u_i turned by the smallest rotation taking a onto c (Rodrigues with k = a x c).
    const VF kx = ay * cz - az * cy, ky = az * cx - ax * cz, kz = ax * cy - ay * cx;
    const VF cs = ax * cx + ay * cy + az * cz;
    const VF Ux = get(b, kUX, i), Uy = get(b, kUY, i), Uz = get(b, kUZ, i);
    const VF kdu = (kx * Ux + ky * Uy + kz * Uz) / vmax(1.0f + cs, splat(1e-6f));
    const VF L = get(b, kLen, i);
    const VF Tx = Px + L * (Ux * cs + (ky * Uz - kz * Uy) + kx * kdu);
    const VF Ty = Py + L * (Uy * cs + (kz * Ux - kx * Uz) + ky * kdu);
    const VF Tz = Pz + L * (Uz * cs + (kx * Uy - ky * Ux) + kz * kdu);
    const VF s_l = get(b, kKL, i);
    const VF Qx = Ox + s_l * (Tx - Ox), Qy = Oy + s_l * (Ty - Oy), Qz = Oz + s_l * (Tz - Oz);
    // The shape correction moves the point without giving it speed (its base moves along): a
    // correction that turned into velocity would make every segment a resonator driven by its
    // parent, with a gain above 1 at resonance, and strands of many segments would ring up.
    put(b, kBX, i, get(b, kBX, i) + (Qx - Ox));
    put(b, kBY, i, get(b, kBY, i) + (Qy - Oy));
    put(b, kBZ, i, get(b, kBZ, i) + (Qz - Oz));
    // Follow the leader: back to the rest length along the current direction.
    const VF Ex = Qx - Px, Ey = Qy - Py, Ez = Qz - Pz;
    const VF L2 = Ex * Ex + Ey * Ey + Ez * Ez;
    const auto ok = L2 > 1e-24f;
    const VF scale = L / vsqrt(vmax(L2, splat(1e-24f)));
    const auto pinned = get(b, kFixed, i) != 0.0f;
    const VF Nx = select(pinned, Ox, select(ok, Px + Ex * scale, Tx));
    const VF Ny = select(pinned, Oy, select(ok, Py + Ey * scale, Ty));
    const VF Nz = select(pinned, Oz, select(ok, Pz + Ez * scale, Tz));
    put(b, kDX, i, select(pinned, zero, Nx - Qx));
    put(b, kDY, i, select(pinned, zero, Ny - Qy));
    put(b, kDZ, i, select(pinned, zero, Nz - Qz));
    put(b, kX, i, Nx);
    put(b, kY, i, Ny);
    put(b, kZ, i, Nz);
    const auto has = L > 0.0f;
    const VF il = get(b, kInvLen, i);
    ax = select(has, Ux, ax);
    ay = select(has, Uy, ay);
    az = select(has, Uz, az);
    cx = select(has, (Nx - Px) * il, cx);
    cy = select(has, (Ny - Py) * il, cy);
    cz = select(has, (Nz - Pz) * il, cz);
    Px = Nx;
    Py = Ny;
    Pz = Nz;
  }
}

// 3. collisions with the body, root to tip, each point final once its row is done. The body is
// still in head coordinates, so a point whose distance to the body was d moves at least d towards
// it before it can touch it: each point keeps a lower bound of its clearance, lowered by how far
// it moved, and is only looked up in the field when the bound runs out (most hanging hair is far
// from the body). The trilinear field's slope is at most sqrt(3) times that of the distance it
// samples, so a sampled distance d gives a bound of (d - margin) / sqrt(3).
//
// Per row: a point whose parent moved is first put back at its rest length from the parent (the
// follow-the-leader correction, kept for the velocity); then, if it lies inside the margin, it is
// moved on the sphere of its segment around the parent onto the margin's tangent plane
// (project_onto_margin). Pushing out along the gradient and restoring the length afterwards would
// pull a point that approaches steeply back inside; the projection keeps both constraints at once.
void collide(Block& b, const BodyCollider& body, const Constants& c) {
  const geom::ScalarGrid& grid = body.distance;
  constexpr float kInvSlope = 0.57735027f;
  const int n = b.n;
  float* x = b.f(kX);
  float* y = b.f(kY);
  float* z = b.f(kZ);
  const float* ox = b.f(kOX);
  const float* oy = b.f(kOY);
  const float* oz = b.f(kOZ);
  float* clear = b.f(kClear);
  const float* len = b.f(kLen);
  const float* fixed = b.f(kFixed);
  float* dx = b.f(kDX);
  float* dy = b.f(kDY);
  float* dz = b.f(kDZ);
  float* nx = b.f(kCX);
  float* ny = b.f(kCY);
  float* nz = b.f(kCZ);
  const Vec3 lo = grid.origin, hi = grid.box_max();
  const FieldLanes field = field_lanes(body, c.margin);
  const VF zero = splat(0.0f);
  MF moved = MF{} + 0;  // per lane: the previous point was moved by this sweep
  store(nx, zero);
  store(ny, zero);
  store(nz, zero);
  for (int i = 1; i < n; ++i) {
    const int o = i * kFloatLanes, p = o - kFloatLanes;
    store(nx + o, zero);
    store(ny + o, zero);
    store(nz + o, zero);
    const VF X = load(x + o), Y = load(y + o), Z = load(z + o);
    const VF mx = X - load(ox + o), my = Y - load(oy + o), mz = Z - load(oz + o);
    VF bound = load(clear + o) - vsqrt(mx * mx + my * my + mz * mz);
    const MF free = load(fixed + o) == 0.0f;
    // Every lane's bound at once; a row where all lanes are clear and no parent moved needs
    // nothing more.
    if (!any(moved) && !any((bound <= 0.0f) & free)) {
      store(clear + o, bound);
      continue;
    }
    const VF Px = load(x + p), Py = load(y + p), Pz = load(z + p);
    const VF L = load(len + o);
    VF Qx = X, Qy = Y, Qz = Z;
    // Back to the rest length from the parent where the parent moved.
    const MF sweep = moved & free;
    if (any(sweep)) {
      const VF Ex = X - Px, Ey = Y - Py, Ez = Z - Pz;
      const VF L2 = Ex * Ex + Ey * Ey + Ez * Ez;
      const MF long_enough = L2 > 1e-24f;
      const VF scale = L / vsqrt(vmax(L2, splat(1e-24f)));
      const MF keep_q = ~long_enough & (L > 0.0f);
      Qx = select(sweep, select(long_enough, Px + Ex * scale, select(keep_q, X, Px)), X);
      Qy = select(sweep, select(long_enough, Py + Ey * scale, select(keep_q, Y, Py)), Y);
      Qz = select(sweep, select(long_enough, Pz + Ez * scale, select(keep_q, Z, Pz)), Z);
      const VF fx = Qx - X, fy = Qy - Y, fz = Qz - Z;  // the length part
      store(dx + o, load(dx + o) + fx);
      store(dy + o, load(dy + o) + fy);
      store(dz + o, load(dz + o) + fz);
      bound -= vsqrt(fx * fx + fy * fy + fz * fz);
    }
    const MF need = ~(bound > 0.0f) & free;
    if (any(need)) {
      // Clear of the body where may_touch says so, and outside the grid's box: by the distance
      // to the box. Elsewhere from the sampled distance, projected out to the margin if closer.
      const MF near = may_touch_lanes(field, Qx, Qy, Qz) & need;
      VF d = splat(0.0f), gx = zero, gy = zero, gz = zero;
      const MF in =
          any(near) ? sample_distance_lanes(field, Qx, Qy, Qz, near, &d, &gx, &gy, &gz) : near;
      bound = select(need,
                     select(in, (d - c.margin) * kInvSlope, box_distance_lanes(Qx, Qy, Qz, lo, hi)),
                     bound);
      const VF gn = vsqrt(gx * gx + gy * gy + gz * gz);
      const MF pushed = in & (d < c.margin) & (gn > 1e-12f) & (L > 0.0f);
      if (any(pushed)) {
        const VF ig = 1.0f / select(pushed, gn, splat(1.0f));
        const VF ux = gx * ig, uy = gy * ig, uz = gz * ig;
        VF Nx, Ny, Nz;
        project_onto_margin(Px, Py, Pz, Qx, Qy, Qz, L, ux, uy, uz, (c.margin - d) * ig, &Nx, &Ny,
                            &Nz);
        Qx = select(pushed, Nx, Qx);
        Qy = select(pushed, Ny, Qy);
        Qz = select(pushed, Nz, Qz);
        store(nx + o, select(pushed, ux, zero));
        store(ny + o, select(pushed, uy, zero));
        store(nz + o, select(pushed, uz, zero));
        bound = select(pushed, zero, bound);
      }
    }
    store(x + o, Qx);
    store(y + o, Qy);
    store(z + o, Qz);
    moved = free & ((Qx != X) | (Qy != Y) | (Qz != Z));
    store(clear + o, select(free, bound, load(clear + o)));
  }
}

// 4. velocities from the positions, with the follow-the-leader damping term, friction and the
// speed clamp. Row i reads the correction (ex, ey, ez) of row i + 1, zero past the tip.
template <bool kContacts>
inline void velocity_row(Block& b, int i, VF ex, VF ey, VF ez, const Constants& c) {
  const VF rvx = (get(b, kX, i) - get(b, kBX, i)) * c.inv_dt;
  const VF rvy = (get(b, kY, i) - get(b, kBY, i)) * c.inv_dt;
  const VF rvz = (get(b, kZ, i) - get(b, kBZ, i)) * c.inv_dt;
  const float k_damp = c.ftl * c.inv_dt;
  VF vx = rvx - k_damp * ex, vy = rvy - k_damp * ey, vz = rvz - k_damp * ez;
  if (kContacts) {
    const VF Nx = get(b, kCX, i), Ny = get(b, kCY, i), Nz = get(b, kCZ, i);
    const VF vn = vx * Nx + vy * Ny + vz * Nz;
    const auto touching = (Nx * Nx + Ny * Ny + Nz * Nz) > 0.5f;
    const VF out = vmax(vn, splat(0.0f));
    const float keep = 1.0f - c.friction;
    vx = select(touching, (vx - vn * Nx) * keep + out * Nx, vx);
    vy = select(touching, (vy - vn * Ny) * keep + out * Ny, vy);
    vz = select(touching, (vz - vn * Nz) * keep + out * Nz, vz);
  }
  const VF v2 = vx * vx + vy * vy + vz * vz;
  const VF limit = c.max_speed / vsqrt(vmax(v2, splat(1e-30f)));
  const VF clamp = select(v2 > c.max_speed * c.max_speed, limit, splat(1.0f));
  const auto pinned = get(b, kFixed, i) != 0.0f;
  put(b, kWX, i, select(pinned, rvx, vx * clamp));
  put(b, kWY, i, select(pinned, rvy, vy * clamp));
  put(b, kWZ, i, select(pinned, rvz, vz * clamp));
}

template <bool kContacts>
void update_velocities(Block& b, const Constants& c) {
  const int n = b.n;
  for (int i = 0; i + 1 < n; ++i)
    velocity_row<kContacts>(b, i, get(b, kDX, i + 1), get(b, kDY, i + 1), get(b, kDZ, i + 1), c);
  const VF zero = splat(0.0f);
  velocity_row<kContacts>(b, n - 1, zero, zero, zero, c);
}

// All substeps of a frame for one block; the CPU time of the collision sweeps and of the rest
// is added to *sim_ms and *col_ms.
void simulate_block(Block& b, const Substep* subs, int substeps, const Constants& c,
                    const BodyCollider* grid, double* sim_ms, double* col_ms) {
  using Clock = std::chrono::steady_clock;
  Clock::duration sim{}, col{};
  for (int s = 0; s < substeps; ++s) {
    const auto a = Clock::now();
    predict_and_constrain(b, subs[s], c);
    const auto bt = Clock::now();
    if (grid) collide(b, *grid, c);
    const auto ct = Clock::now();
    if (grid)
      update_velocities<true>(b, c);
    else
      update_velocities<false>(b, c);
    const auto d = Clock::now();
    sim += (bt - a) + (d - ct);
    col += ct - bt;
  }
  *sim_ms = std::chrono::duration<double, std::milli>(sim).count();
  *col_ms = std::chrono::duration<double, std::milli>(col).count();
}
