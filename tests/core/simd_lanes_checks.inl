// Every helper of core/simd/lanes.inl on the inputs of test_simd_lanes.cpp, included there once
// per instruction set inside a namespace, after core/simd/lanes.inl. Writes the lanes out so the
// test compares them with scalar results outside the target-specific code. No include guard.

inline LaneResults run_lanes() {
  LaneResults r;
  r.float_lanes = kFloatLanes;
  r.double_lanes = kDoubleLanes;
  r.fused = SS_SIMD_FMA != 0;

  const VF a = load(kFloatA), b = load(kFloatB), c = load(kFloatC);
  const MF ma = a < b;
  store(r.f.splat, splat(kFloatA[0]));
  store(r.f.splat_zero, splat(-0.0f));
  store(r.f.broadcast, broadcast(kFloatA[0]));
  store(r.f.broadcast_zero, broadcast(-0.0f));
  store(r.f.loaded, a);
  store(r.f.selected, select(ma, a, c));
  store(r.f.zeroed, zero_unless(ma, c));
  store(r.f.min, vmin(a, b));
  store(r.f.max, vmax(a, b));
  store(r.f.abs, vabs(a));
  store(r.f.sqrt, vsqrt(vabs(b)));
  store(r.f.fmadd, fmadd(a, b, c));
  const MF chosen = select(ma, MF{} + 1, MF{} + 2);
  std::memcpy(r.f.selected_int, &chosen, sizeof(chosen));
  MF idx;
  for (int l = 0; l < kFloatLanes; ++l) idx[l] = kGatherIndex[l];
  store(r.f.gathered, gather(kTable, idx));
  MF one{};
  one[kFloatLanes - 1] = -1;
  r.f.any_none = any(MF{});
  r.f.any_last = any(one);

  const VD x = load(kDoubleA), y = load(kDoubleB);
  const ML mx = x < y;
  store(r.d.splat, splat(kDoubleA[0]));
  store(r.d.splat_zero, splat(-0.0));
  store(r.d.broadcast, broadcast(kDoubleA[0]));
  store(r.d.broadcast_zero, broadcast(-0.0));
  store(r.d.selected, select(mx, x, y));
  store(r.d.zeroed, zero_unless(mx, y));
  store(r.d.min, vmin(x, y));
  store(r.d.max, vmax(x, y));
  store(r.d.abs, vabs(x));
  const VD finite = load(kDoubleFinite);
  const VI ints = to_int(finite);
  std::memcpy(r.d.to_int, &ints, sizeof(ints));
  store(r.d.to_double, to_double(ints));
  const ML wide = widen(ints);
  std::memcpy(r.d.widened, &wide, sizeof(wide));
  r.d.hmin = hmin(finite);
  r.d.hmax = hmax(finite);
  r.d.hsum = hsum(finite);
  VI at;
  for (int l = 0; l < kDoubleLanes; ++l) at[l] = kGatherIndex[l];
  store(r.d.gathered, gather_as_double(kTable, at));
  VD first, second;
  gather_pair_as_double(kTable, at, &first, &second);
  store(r.d.first, first);
  store(r.d.second, second);
  const VU words = gather(kWords, at);
  std::memcpy(r.d.words, &words, sizeof(words));
  const VU bits = popcount(words);
  std::memcpy(r.d.popcount, &bits, sizeof(bits));
  ML last{};
  last[kDoubleLanes - 1] = -1;
  r.d.any_none = any(ML{});
  r.d.any_last = any(last);

#if SS_SIMD_BYTES <= 32
  r.rows = true;
  store(r.f.prefix, prefix_sum(c));
  store(r.f.last, broadcast_last(c));
  store_row(r.f.row_full, a, b, c, kFloatLanes);
  store_row(r.f.row_part, a, b, c, kFloatLanes - 1);
#endif
  return r;
}
