// The sphere-check kernel, written once over a 4-lane type and included by
// sphere_kernel_scalar.cpp (lanes one after the other) and sphere_kernel_avx2.cpp (one AVX2
// register per value). Both define, in their own namespace:
//   V (4 doubles), M (4 booleans), set1, load, store, +, -, *, vsqrt, vmin (a < b ? a : b),
//   vmax (a > b ? a : b), vabs, vfloor, lt, le, mand, mor, mandnot (a and not b), any, all,
//   select (m ? a : b).
// Only IEEE-exact operations (no fused multiply-add: both files are built with
// -ffp-contract=off), so both give bit-identical results and the same verdicts.
// Included inside the namespace of the lane type; not a header of its own.

/// sin and cos of every lane: Cody-Waite reduction by pi/2, Taylor polynomials on [-pi/4, pi/4]
/// (error < 1e-13 for |x| < 1e3, far below the 1e-5 m padding of the spheres).
inline void sincos(V x, V& s, V& c) {
  const V k = vfloor(x * set1(0.63661977236758134308) + set1(0.5));
  const V r = (x - k * set1(1.57079632673412561417e+00)) - k * set1(6.07710050650619224932e-11);
  const V r2 = r * r;
  const V sp =
      r + r * r2 *
              (set1(-1.0 / 6) +
               r2 * (set1(1.0 / 120) +
                     r2 * (set1(-1.0 / 5040) +
                           r2 * (set1(1.0 / 362880) +
                                 r2 * (set1(-1.0 / 39916800) + r2 * set1(1.0 / 6227020800))))));
  const V cp =
      set1(1.0) - set1(0.5) * r2 +
      r2 * r2 *
          (set1(1.0 / 24) +
           r2 * (set1(-1.0 / 720) +
                 r2 * (set1(1.0 / 40320) +
                       r2 * (set1(-1.0 / 3628800) +
                             r2 * (set1(1.0 / 479001600) + r2 * set1(-1.0 / 87178291200.0))))));
  const V quadrant = k - set1(4.0) * vfloor(k * set1(0.25));  // 0, 1, 2, 3
  const M q1 = mand(lt(set1(0.5), quadrant), lt(quadrant, set1(1.5)));
  const M q2 = mand(lt(set1(1.5), quadrant), lt(quadrant, set1(2.5)));
  const M q3 = lt(set1(2.5), quadrant);
  const M swap = mor(q1, q3);
  const V s0 = select(swap, cp, sp), c0 = select(swap, sp, cp);
  s = select(mor(q2, q3), set1(0.0) - s0, s0);
  c = select(mor(q1, q2), set1(0.0) - c0, c0);
}

/// Squared distance from world point p to the core of obstacle o (0 inside).
inline V coreDistanceSq(const SphereChecker::ObstacleData& o, V px, V py, V pz) {
  const V dx = px - set1(o.origin[0]), dy = py - set1(o.origin[1]), dz = pz - set1(o.origin[2]);
  const auto& m = o.world_to_local;
  switch (o.kind) {
    case SphereChecker::ObstacleKind::Point:
      return dx * dx + dy * dy + dz * dz;
    case SphereChecker::ObstacleKind::Segment: {
      const V lx = set1(m[0]) * dx + set1(m[1]) * dy + set1(m[2]) * dz;
      const V ly = set1(m[3]) * dx + set1(m[4]) * dy + set1(m[5]) * dz;
      const V lz = set1(m[6]) * dx + set1(m[7]) * dy + set1(m[8]) * dz;
      const V ez = vmax(vabs(lz) - set1(o.half[2]), set1(0.0));
      return lx * lx + ly * ly + ez * ez;
    }
    case SphereChecker::ObstacleKind::Box: {
      const V lx = set1(m[0]) * dx + set1(m[1]) * dy + set1(m[2]) * dz;
      const V ly = set1(m[3]) * dx + set1(m[4]) * dy + set1(m[5]) * dz;
      const V lz = set1(m[6]) * dx + set1(m[7]) * dy + set1(m[8]) * dz;
      const V ex = vmax(vabs(lx) - set1(o.half[0]), set1(0.0));
      const V ey = vmax(vabs(ly) - set1(o.half[1]), set1(0.0));
      const V ez = vmax(vabs(lz) - set1(o.half[2]), set1(0.0));
      return ex * ex + ey * ey + ez * ez;
    }
    case SphereChecker::ObstacleKind::Cylinder: {
      const V lx = set1(m[0]) * dx + set1(m[1]) * dy + set1(m[2]) * dz;
      const V ly = set1(m[3]) * dx + set1(m[4]) * dy + set1(m[5]) * dz;
      const V lz = set1(m[6]) * dx + set1(m[7]) * dy + set1(m[8]) * dz;
      const V er = vmax(vsqrt(lx * lx + ly * ly) - set1(o.half[0]), set1(0.0));
      const V ez = vmax(vabs(lz) - set1(o.half[2]), set1(0.0));
      return er * er + ez * ez;
    }
  }
  return set1(0.0);
}

/// Forward kinematics of every body, four configurations (data.q, lane-major).
inline void bodyPoses(const SphereChecker& checker, SphereCheckData& data) {
  const auto& bodies = checker.bodies();
  double* pose = data.body_pose.data();
  for (int i = 0; i < 12; ++i) store(pose + 4 * i, set1(i == 0 || i == 4 || i == 8 ? 1.0 : 0.0));
  for (std::size_t b = 1; b < bodies.size(); ++b) {
    const SphereChecker::BodyData& body = bodies[b];
    const double* parent = data.body_pose.data() + 48 * static_cast<std::size_t>(body.parent);
    double* out = pose + 48 * b;
    V r[9], t[3];
    const auto& pr = body.rotation;
    const auto& pt = body.translation;
    for (int i = 0; i < 3; ++i) {
      const V a0 = load(parent + 4 * (3 * i)), a1 = load(parent + 4 * (3 * i + 1)),
              a2 = load(parent + 4 * (3 * i + 2));
      for (int j = 0; j < 3; ++j)
        r[3 * i + j] = a0 * set1(pr[j]) + a1 * set1(pr[3 + j]) + a2 * set1(pr[6 + j]);
      t[i] = a0 * set1(pt[0]) + a1 * set1(pt[1]) + a2 * set1(pt[2]) + load(parent + 4 * (9 + i));
    }
    if (body.variable >= 0) {
      const V theta =
          set1(body.multiplier) * load(data.q.data() + 4 * body.variable) + set1(body.offset);
      if (body.prismatic) {
        for (int i = 0; i < 3; ++i) t[i] = t[i] + r[3 * i + 2] * theta;
      } else {
        V s, c;
        sincos(theta, s, c);
        for (int i = 0; i < 3; ++i) {
          const V x = r[3 * i], y = r[3 * i + 1];
          r[3 * i] = x * c + y * s;
          r[3 * i + 1] = y * c - x * s;
        }
      }
    }
    for (int i = 0; i < 9; ++i) store(out + 4 * i, r[i]);
    for (int i = 0; i < 3; ++i) store(out + 4 * (9 + i), t[i]);
  }
}

/// World point of body-frame point (x, y, z) on `body`.
inline void toWorld(const SphereCheckData& data, int body, double x, double y, double z, V& wx,
                    V& wy, V& wz) {
  const double* p = data.body_pose.data() + 48 * static_cast<std::size_t>(body);
  const V bx = set1(x), by = set1(y), bz = set1(z);
  wx = load(p) * bx + load(p + 4) * by + load(p + 8) * bz + load(p + 36);
  wy = load(p + 12) * bx + load(p + 16) * by + load(p + 20) * bz + load(p + 40);
  wz = load(p + 24) * bx + load(p + 28) * by + load(p + 32) * bz + load(p + 44);
}

inline void ensureClusters(const SphereChecker& checker, SphereCheckData& data, int g) {
  if (data.cluster_ready[static_cast<std::size_t>(g)]) return;
  const SphereChecker::Group& group = checker.groups()[static_cast<std::size_t>(g)];
  for (int c = group.cluster_begin; c < group.cluster_end; ++c) {
    const SphereChecker::Cluster& cluster = checker.clusters()[static_cast<std::size_t>(c)];
    V x, y, z;
    toWorld(data, group.body, cluster.centre[0], cluster.centre[1], cluster.centre[2], x, y, z);
    double* out = data.cluster_centre.data() + 12 * static_cast<std::size_t>(c);
    store(out, x), store(out + 4, y), store(out + 8, z);
  }
  data.cluster_ready[static_cast<std::size_t>(g)] = 1;
}

/// World centres of one cluster's spheres, once per call.
inline void ensureSpheres(const SphereChecker& checker, SphereCheckData& data, int c) {
  if (data.sphere_ready[static_cast<std::size_t>(c)]) return;
  const SphereChecker::Cluster& cluster = checker.clusters()[static_cast<std::size_t>(c)];
  const int body = checker.groups()[static_cast<std::size_t>(cluster.group)].body;
  for (int s = cluster.begin; s < cluster.end; ++s) {
    const auto i = static_cast<std::size_t>(s);
    V x, y, z;
    toWorld(data, body, checker.sphereX()[i], checker.sphereY()[i], checker.sphereZ()[i], x, y, z);
    double* out = data.sphere_centre.data() + 12 * i;
    store(out, x), store(out + 4, y), store(out + 8, z);
  }
  data.sphere_ready[static_cast<std::size_t>(c)] = 1;
}

/// mode 0 (check): out[l] = 1 when lane l is free, -1 when it collides; stops when every lane
/// collides. mode 1 (edge clearance): out[l] = the smallest gap / rate (data's inverse rates),
/// bounding spheres used beyond the descend margin; stops when some lane collides (out <= 0).
/// mode 2 (exact clearance): out[l] = the smallest gap [m] over every sphere pair.
inline void evaluate(const SphereChecker& checker, SphereCheckData& data, int mode, double* out) {
  bodyPoses(checker, data);
  const auto& groups = checker.groups();
  std::fill(data.sphere_ready.begin(), data.sphere_ready.end(), std::uint8_t{0});
  std::fill(data.cluster_ready.begin(), data.cluster_ready.end(), std::uint8_t{0});
  for (std::size_t g = 0; g < groups.size(); ++g) {
    V x, y, z;
    toWorld(data, groups[g].body, groups[g].centre[0], groups[g].centre[1], groups[g].centre[2], x,
            y, z);
    double* c = data.group_centre.data() + 12 * g;
    store(c, x), store(c + 4, y), store(c + 8, z);
  }
  const double* centres = data.sphere_centre.data();
  const auto& sr = checker.sphereR();
  const double margin = mode == 1 ? checker.options().descend_margin : 0.0;
  M colliding = lt(set1(1.0), set1(0.0));  // all false
  V best = set1(std::numeric_limits<double>::infinity());
  const auto& clusters = checker.clusters();
  // a cluster's spheres are looked at when its bounding sphere (squared centre distance d2 to
  // the other side, radius sum `reach`) may touch in a live lane (check) or is nearer than the
  // margin (edge clearance: else its gap bounds its spheres' gaps)
  const auto clusterDescend = [&](V d2, double reach, V inv) {
    if (mode == 0) return any(mandnot(lt(d2, set1(reach * reach)), colliding));
    const V gap = vsqrt(d2) - set1(reach);
    if (any(lt(gap, set1(margin)))) return true;
    best = vmin(best, gap * inv);
    return false;
  };
  const auto finish = [&] {
    if (mode == 0)
      store(out, select(colliding, set1(-1.0), set1(1.0)));
    else
      store(out, best);
  };
  // ---- environment ----
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const SphereChecker::Group& group = groups[g];
    const double* gc = data.group_centre.data() + 12 * g;
    const V gx = load(gc), gy = load(gc + 4), gz = load(gc + 8);
    const V inv = set1(mode == 1 ? data.group_inv_rate[g] : 1.0);
    for (const SphereChecker::ObstacleData& o : checker.obstacles()) {
      const V d2 = coreDistanceSq(o, gx, gy, gz);
      bool descend = mode == 2;
      if (mode == 0) {
        const V reach = set1(o.inflate + group.radius);
        descend = any(mandnot(lt(d2, reach * reach), colliding));
      } else if (mode == 1) {
        const V gap = vsqrt(d2) - set1(o.inflate + group.radius);
        if (any(lt(gap, set1(margin))))
          descend = true;
        else
          best = vmin(best, gap * inv);
      }
      if (!descend) continue;
      ensureClusters(checker, data, static_cast<int>(g));
      for (int c = group.cluster_begin; c < group.cluster_end; ++c) {
        const SphereChecker::Cluster& cluster = clusters[static_cast<std::size_t>(c)];
        const double* cc = data.cluster_centre.data() + 12 * static_cast<std::size_t>(c);
        if (mode != 2 && !clusterDescend(coreDistanceSq(o, load(cc), load(cc + 4), load(cc + 8)),
                                         o.inflate + cluster.radius, inv))
          continue;
        ensureSpheres(checker, data, c);
        for (int s = cluster.begin; s < cluster.end; ++s) {
          const double* p = centres + 12 * static_cast<std::size_t>(s);
          const V sd2 = coreDistanceSq(o, load(p), load(p + 4), load(p + 8));
          const double reach = o.inflate + sr[static_cast<std::size_t>(s)];
          if (mode == 0)
            colliding = mor(colliding, lt(sd2, set1(reach * reach)));
          else
            best = vmin(best, (vsqrt(sd2) - set1(reach)) * inv);
        }
      }
      if (mode == 0 && all(colliding)) return finish();
      if (mode == 1 && any(le(best, set1(0.0)))) return finish();
    }
  }
  // ---- self ----
  const auto& pairs = checker.selfPairs();
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const auto a = static_cast<std::size_t>(pairs[p][0]), b = static_cast<std::size_t>(pairs[p][1]);
    const double* ga = data.group_centre.data() + 12 * a;
    const double* gb = data.group_centre.data() + 12 * b;
    const V dx = load(ga) - load(gb), dy = load(ga + 4) - load(gb + 4),
            dz = load(ga + 8) - load(gb + 8);
    const V d2 = dx * dx + dy * dy + dz * dz;
    const double reach = groups[a].radius + groups[b].radius;
    const V inv = set1(mode == 1 ? data.pair_inv_rate[p] : 1.0);
    bool descend = mode == 2;
    if (mode == 0) {
      descend = any(mandnot(lt(d2, set1(reach * reach)), colliding));
    } else if (mode == 1) {
      const V gap = vsqrt(d2) - set1(reach);
      if (any(lt(gap, set1(margin))))
        descend = true;
      else
        best = vmin(best, gap * inv);
    }
    if (!descend) continue;
    ensureClusters(checker, data, static_cast<int>(a));
    ensureClusters(checker, data, static_cast<int>(b));
    for (int ca = groups[a].cluster_begin; ca < groups[a].cluster_end; ++ca)
      for (int cb = groups[b].cluster_begin; cb < groups[b].cluster_end; ++cb) {
        const SphereChecker::Cluster& ka = clusters[static_cast<std::size_t>(ca)];
        const SphereChecker::Cluster& kb = clusters[static_cast<std::size_t>(cb)];
        if (mode != 2) {
          const double* pa = data.cluster_centre.data() + 12 * static_cast<std::size_t>(ca);
          const double* pb = data.cluster_centre.data() + 12 * static_cast<std::size_t>(cb);
          const V fx = load(pa) - load(pb), fy = load(pa + 4) - load(pb + 4),
                  fz = load(pa + 8) - load(pb + 8);
          if (!clusterDescend(fx * fx + fy * fy + fz * fz, ka.radius + kb.radius, inv)) continue;
        }
        ensureSpheres(checker, data, ca);
        ensureSpheres(checker, data, cb);
        for (int i = ka.begin; i < ka.end; ++i) {
          const double* pi = centres + 12 * static_cast<std::size_t>(i);
          const V ix = load(pi), iy = load(pi + 4), iz = load(pi + 8);
          const double ri = sr[static_cast<std::size_t>(i)];
          for (int j = kb.begin; j < kb.end; ++j) {
            const double* pj = centres + 12 * static_cast<std::size_t>(j);
            const V ex = ix - load(pj), ey = iy - load(pj + 4), ez = iz - load(pj + 8);
            const V e2 = ex * ex + ey * ey + ez * ez;
            const double rr = ri + sr[static_cast<std::size_t>(j)];
            if (mode == 0)
              colliding = mor(colliding, lt(e2, set1(rr * rr)));
            else
              best = vmin(best, (vsqrt(e2) - set1(rr)) * inv);
          }
        }
      }
    if (mode == 0 && all(colliding)) return finish();
    if (mode == 1 && any(le(best, set1(0.0)))) return finish();
  }
  finish();
}
