// Vector kernels of the fast orientation map, included once per instruction set by
// orientation_map.cpp inside a namespace, after core/simd/lanes.inl: V is its float vector (VF),
// kLanes its kFloatLanes, and kRegisterBlock the accumulator vectors per matrix row.
// Everything here works on one block of kBlock consecutive pixels of a tile row.

// The signed orbit sums (see Plan) for the block starting at tile column xb of tile row y; T is
// the tile with its 8-pixel halo, row stride ts; S gets kBlock floats per sum.
inline void build_sums(const Plan& plan, const float* T, int ts, int y, int xb, float* S) {
  // The sample at offset (dx, dy) from the block's pixels.
  auto at = [&](int dx, int dy, int i) {
    return load(T + static_cast<std::ptrdiff_t>(y + kHalo + dy) * ts + xb + kHalo + dx + i);
  };
  for (const Orbit& o : plan.orbits) {
    const int x = o.x, yy = o.y;
    for (int i = 0; i < kBlock; i += kLanes) {
      if (o.type == 0) {
        store(S + o.row[0] * kBlock + i, at(0, 0, i));
      } else if (o.type == 1) {  // (0, ±y) and (±y, 0)
        const V pe = at(0, yy, i) + at(0, -yy, i);
        const V pt = at(yy, 0, i) + at(-yy, 0, i);
        store(S + o.row[0] * kBlock + i, pe + pt);
        store(S + o.row[1] * kBlock + i, pe - pt);
      } else if (o.type == 2) {  // (±x, ±x)
        const V pe = at(x, x, i) + at(-x, -x, i);
        const V pm = at(-x, x, i) + at(x, -x, i);
        store(S + o.row[0] * kBlock + i, pe + pm);
        store(S + o.row[2] * kBlock + i, pe - pm);
      } else {  // the point pairs of 1, M, T and MT, then their signed sums
        const V pe = at(x, yy, i) + at(-x, -yy, i);
        const V pm = at(-x, yy, i) + at(x, -yy, i);
        const V pt = at(yy, x, i) + at(-yy, -x, i);
        const V pmt = at(-yy, x, i) + at(yy, -x, i);
        const V e_plus = pe + pm, e_minus = pe - pm;
        const V t_plus = pt + pmt, t_minus = pt - pmt;
        store(S + o.row[0] * kBlock + i, e_plus + t_plus);
        store(S + o.row[1] * kBlock + i, e_plus - t_plus);
        store(S + o.row[2] * kBlock + i, e_minus + t_minus);
        store(S + o.row[3] * kBlock + i, e_minus - t_minus);
      }
    }
  }
}

// Q (180 rows of kBlock) = A S, A the plan's sparse-by-block 180 x 137 matrix. Each row block of
// six rows runs over the sums its kernels use; the six rows times kRegisterBlock vectors of
// accumulators stay in registers.
inline void multiply(const Plan& plan, const float* S, float* Q) {
  for (const RowBlock& rb : plan.blocks) {
    const int n = static_cast<int>(rb.col_offsets.size());
    const int* cols = rb.col_offsets.data();
    const float* coef = rb.coef.data();
    for (int part = 0; part < kBlock; part += kRegisterBlock * kLanes) {
      V acc[kBlockRows][kRegisterBlock];
#pragma GCC unroll 8
      for (int r = 0; r < kBlockRows; ++r)
#pragma GCC unroll 8
        for (int v = 0; v < kRegisterBlock; ++v) acc[r][v] = broadcast(0.0f);
      for (int j = 0; j < n; ++j) {
        const float* s = S + cols[j] + part;
        V sv[kRegisterBlock];
#pragma GCC unroll 8
        for (int v = 0; v < kRegisterBlock; ++v) sv[v] = load(s + v * kLanes);
        const float* a = coef + j * kBlockRows;
#pragma GCC unroll 8
        for (int r = 0; r < kBlockRows; ++r) {
          const V ar = broadcast(a[r]);
#pragma GCC unroll 8
          for (int v = 0; v < kRegisterBlock; ++v) acc[r][v] = fmadd(ar, sv[v], acc[r][v]);
        }
      }
#pragma GCC unroll 8
      for (int r = 0; r < kBlockRows; ++r)
#pragma GCC unroll 8
        for (int v = 0; v < kRegisterBlock; ++v)
          store(Q + (rb.first_row + r) * kBlock + part + v * kLanes, acc[r][v]);
    }
  }
}

// From Q: F_b = |R_b| into F (180 rows of kBlock), and per pixel the first bin of the maximum,
// the maximum, the sum of F, eq. 1's weighted sum (in degrees^2) and how many bins lie within
// `margin[i]` of the maximum (the maximum itself included).
inline void reduce(const Plan& plan, const float* Q, const float* margin, float* F,
                   BlockResult& out) {
  constexpr int kVectors = kBlock / kLanes;
  V sum[kVectors];
  for (int v = 0; v < kVectors; ++v) sum[v] = broadcast(0.0f);
  auto put = [&](int bin, int v, V r) {
    const V f = vabs(r);
    store(F + bin * kBlock + v * kLanes, f);
    sum[v] += f;
  };
  // R_{h.b} = sum_chi chi(h) R_b^chi for the bins of each representative b.
  for (int b = 0; b <= 45; ++b) {
    const float* q0 = Q + plan.q_row[0][b] * kBlock;
    if (b == 0 || b == 45) {
      const float* q1 = Q + plan.q_row[b == 0 ? 1 : 2][b] * kBlock;
      for (int v = 0; v < kVectors; ++v) {
        const V x0 = load(q0 + v * kLanes), x1 = load(q1 + v * kLanes);
        put(b, v, x0 + x1);
        put(b == 0 ? 90 : 135, v, x0 - x1);
      }
      continue;
    }
    const float* q1 = Q + plan.q_row[1][b] * kBlock;
    const float* q2 = Q + plan.q_row[2][b] * kBlock;
    const float* q3 = Q + plan.q_row[3][b] * kBlock;
    for (int v = 0; v < kVectors; ++v) {
      const int o = v * kLanes;
      const V x0 = load(q0 + o), x1 = load(q1 + o), x2 = load(q2 + o), x3 = load(q3 + o);
      const V a1 = x0 + x1, a2 = x0 - x1, b1 = x2 + x3, b2 = x2 - x3;
      put(b, v, a1 + b1);
      put(kOrientationBins - b, v, a1 - b1);
      put(90 - b, v, a2 + b2);
      put(90 + b, v, a2 - b2);
    }
  }
  for (int v = 0; v < kVectors; ++v) {
    const int i = v * kLanes;
    // Ascending bins with a strict comparison: the first maximum wins, as numpy's argmax.
    V best = broadcast(-1.0f), arg = broadcast(0.0f);
    for (int b = 0; b < kOrientationBins; ++b) {
      const V f = load(F + b * kBlock + i);
      arg = select(f > best, broadcast(static_cast<float>(b)), arg);
      best = vmax(best, f);
    }
    const V threshold = best - load(margin + i);
    const V full = broadcast(static_cast<float>(kOrientationBins)), one = broadcast(1.0f);
    V weighted = broadcast(0.0f), close = broadcast(0.0f);
    for (int b = 0; b < kOrientationBins; ++b) {
      const V f = load(F + b * kBlock + i);
      const V d0 = vabs(arg - broadcast(static_cast<float>(b)));
      const V d = vmin(d0, full - d0);
      weighted = fmadd(f, d * d, weighted);
      close += select(f >= threshold, one, broadcast(0.0f));
    }
    store(out.bin + i, arg);
    store(out.peak + i, best);
    store(out.sum + i, sum[v]);
    store(out.weighted + i, weighted);
    store(out.close + i, close);
  }
}

// Sums of squares of the tile over the 17-row windows: V2[y][c] for every tile row y and buffer
// column c.
inline void column_energy(const float* T, int ts, int rows, float* V2) {
  for (int y = 0; y < rows; ++y) {
    float* dst = V2 + static_cast<std::ptrdiff_t>(y) * ts;
    for (int c = 0; c < ts; c += kLanes) store(dst + c, broadcast(0.0f));
    for (int dy = 0; dy < 2 * kHalo + 1; ++dy) {
      const float* src = T + static_cast<std::ptrdiff_t>(y + dy) * ts;
      for (int c = 0; c < ts; c += kLanes) {
        const V s = load(src + c);
        store(dst + c, fmadd(s, s, load(dst + c)));
      }
    }
  }
}

// The 17x17 energy of the block's pixels from V2, times `scale`, into margin.
inline void block_margin(const float* V2row, int xb, float scale, float* margin) {
  for (int i = 0; i < kBlock; i += kLanes) {
    V e = broadcast(0.0f);
    for (int dx = 0; dx < 2 * kHalo + 1; ++dx) e += load(V2row + xb + i + dx);
    store(margin + i, e);
  }
  for (int i = 0; i < kBlock; ++i) margin[i] = scale * std::sqrt(margin[i]);
}
