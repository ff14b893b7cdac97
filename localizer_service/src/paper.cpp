#include "uavloc/localization/paper.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "uavloc/localization/lsq.hpp"
#include "uavloc/runtime/clock.hpp"

#include "fit_common.hpp"

namespace uavloc::localization {
namespace {

using namespace detail;

using Ms = std::vector<const Measurement*>;
using Vec2 = Eigen::Vector2d;

constexpr double kPi = std::numbers::pi;
constexpr double kSegmentGap_s = 2.0;       // a longer silence starts a new segment
constexpr double kSegmentOffLine_m = 2.0;   // a waypoint this far off the segment's line: a turn
constexpr double kSegmentHeading_m = 3.0;   // the line is fixed once a waypoint is this far
constexpr double kMinTriangleAngle_rad = 2.0 * kPi / 180;  // below: a degenerate triple
constexpr double kCloseWindowFactor = 3.0;  // fallback window: 3 tau
constexpr double kOmniTriangle_rad = 10.0 * kPi / 180;  // OMNI's triple: no flatter triangle

Vec2 xy(const Measurement* m) { return m->waypoint_m.head<2>(); }

struct Usable {
  Ms ms;  // canonical order
  size_t too_near = 0;
};

Usable usable(std::span<const Measurement> measurements, const AlgorithmParams& p) {
  Usable u;
  for (const Measurement& m : measurements) {
    if (!m.waypoint_m.allFinite() || !std::isfinite(m.slant_m) || m.slant_m <= 0 ||
        !std::isfinite(m.ground_m))
      continue;
    if (m.ground_m < p.min_ground_distance_m) {
      ++u.too_near;
      continue;
    }
    u.ms.push_back(&m);
  }
  std::sort(u.ms.begin(), u.ms.end(),
            [](const Measurement* a, const Measurement* b) { return canonical_less(*a, *b); });
  return u;
}

NotLocalized too_few(const Usable& u, size_t need, const AlgorithmParams& p) {
  return NotLocalized{format("insufficient: %zu usable measurements, need %zu (%zu nearer than "
                             "d_min %.1f m excluded)",
                             u.ms.size(), need, u.too_near, p.min_ground_distance_m),
                      u.ms.size()};
}

// Straight segments of the flight (per drone, in stamp order).
std::vector<Ms> segments(const Ms& ms) {
  Ms sorted = ms;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Measurement* a, const Measurement* b) {
    if (a->drone_id != b->drone_id) return a->drone_id < b->drone_id;
    return a->stamp_ns < b->stamp_ns;
  });
  std::vector<Ms> out;
  std::optional<Vec2> dir;
  for (const Measurement* m : sorted) {
    bool split = out.empty();
    if (!split) {
      const Measurement* first = out.back().front();
      const Measurement* last = out.back().back();
      if (last->drone_id != m->drone_id ||
          ns_to_s(m->stamp_ns - last->stamp_ns) > kSegmentGap_s) {
        split = true;
      } else if (dir) {
        const Vec2 rel = xy(m) - xy(first);
        const double off = std::abs(rel.x() * dir->y() - rel.y() * dir->x());
        if (off > kSegmentOffLine_m || rel.dot(*dir) < (xy(last) - xy(first)).dot(*dir) - 1.0)
          split = true;
      } else if ((xy(m) - xy(first)).norm() >= kSegmentHeading_m) {
        dir = (xy(m) - xy(first)).normalized();
      }
    }
    if (split) {
      out.emplace_back();
      dir.reset();
    }
    out.back().push_back(m);
  }
  return out;
}

// The two crossings of the circle of radius d on one segment: the first and the last waypoint
// within the window (tau, else the closest within 3 tau). With A0 (the waypoint before A1) and A3
// (after A2) when they exist.
struct Crossing {
  const Measurement* a0 = nullptr;
  const Measurement* a1 = nullptr;
  const Measurement* a2 = nullptr;
  const Measurement* a3 = nullptr;
  double chord_m = 0;
  size_t segment = 0;
};

std::vector<const Measurement*> at_distance(const Ms& seg, const AlgorithmParams& p) {
  std::vector<const Measurement*> in;
  for (const Measurement* m : seg)
    if (std::abs(m->ground_m - p.target_ground_m) <= p.ground_tolerance_m) in.push_back(m);
  if (!in.empty()) return in;
  const Measurement* best = nullptr;
  for (const Measurement* m : seg)
    if (std::abs(m->ground_m - p.target_ground_m) <= kCloseWindowFactor * p.ground_tolerance_m &&
        (!best || std::abs(m->ground_m - p.target_ground_m) <
                      std::abs(best->ground_m - p.target_ground_m)))
      best = m;
  if (best) in.push_back(best);
  return in;
}

// within_d (IoC, IoA): A1, A2 are the first and last waypoint with d_i <= d exactly, A0 and A3
// must exist (the circle was entered and left on the segment).
std::vector<Crossing> crossings(const std::vector<Ms>& segs, const AlgorithmParams& p,
                                bool within_d = false) {
  std::vector<Crossing> out;
  for (size_t s = 0; s < segs.size(); ++s) {
    const Ms& seg = segs[s];
    // First / last waypoint with d_i <= d + tau: the circle is entered there and left there.
    size_t i1 = seg.size(), i2 = 0;
    for (size_t i = 0; i < seg.size(); ++i) {
      if (seg[i]->ground_m <= p.target_ground_m + (within_d ? 0.0 : p.ground_tolerance_m)) {
        i1 = std::min(i1, i);
        i2 = i;
      }
    }
    if (i1 >= seg.size() || i2 <= i1) continue;
    // Both must be at distance d (not the segment's end inside the circle).
    if (within_d) {
      if (i1 == 0 || i2 + 1 >= seg.size()) continue;
    } else if (std::abs(seg[i1]->ground_m - p.target_ground_m) >
                   kCloseWindowFactor * p.ground_tolerance_m ||
               std::abs(seg[i2]->ground_m - p.target_ground_m) >
                   kCloseWindowFactor * p.ground_tolerance_m) {
      continue;
    }
    Crossing c;
    c.a1 = seg[i1];
    c.a2 = seg[i2];
    c.a0 = i1 > 0 ? seg[i1 - 1] : nullptr;
    c.a3 = i2 + 1 < seg.size() ? seg[i2 + 1] : nullptr;
    c.chord_m = (xy(c.a2) - xy(c.a1)).norm();
    c.segment = s;
    if (c.chord_m >= 1.0) out.push_back(c);
  }
  // Best-conditioned first: chord closest to d sqrt(2); ties by segment order.
  const double ideal = p.target_ground_m * std::sqrt(2.0);
  std::stable_sort(out.begin(), out.end(), [&](const Crossing& a, const Crossing& b) {
    return std::abs(a.chord_m - ideal) < std::abs(b.chord_m - ideal);
  });
  return out;
}

double triangle_min_angle_rad(const Vec2& a, const Vec2& b, const Vec2& c) {
  auto angle = [](const Vec2& o, const Vec2& u, const Vec2& v) {
    const Vec2 e1 = u - o, e2 = v - o;
    const double n = e1.norm() * e2.norm();
    if (n <= 0) return 0.0;
    return std::acos(std::clamp(e1.dot(e2) / n, -1.0, 1.0));
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

// Least squares trilateration of a few measurements: the linear solution (first circle equation
// subtracted from the others), then Gauss-Newton on the slant residuals.
std::optional<Vec2> trilaterate(const Ms& t, const AlgorithmParams& p) {
  const auto n = static_cast<Eigen::Index>(t.size());
  if (n < 3) return std::nullopt;
  Eigen::MatrixXd A(n - 1, 2);
  Eigen::VectorXd b(n - 1);
  const Vec2 w0 = xy(t[0]);
  for (Eigen::Index i = 1; i < n; ++i) {
    const Vec2 wi = xy(t[static_cast<size_t>(i)]);
    A.row(i - 1) = 2.0 * (wi - w0).transpose();
    b(i - 1) = wi.squaredNorm() - w0.squaredNorm() - t[static_cast<size_t>(i)]->ground_m *
                                                          t[static_cast<size_t>(i)]->ground_m +
               t[0]->ground_m * t[0]->ground_m;
  }
  Vec2 x = A.colPivHouseholderQr().solve(b);
  if (!x.allFinite()) return std::nullopt;
  auto cost = [&](const Vec2& q) {
    double c = 0;
    for (const Measurement* m : t) {
      const double r = (m->waypoint_m - Eigen::Vector3d(q.x(), q.y(), p.gd_height_m)).norm() -
                       m->slant_m;
      c += r * r;
    }
    return c;
  };
  for (int it = 0; it < p.max_iterations; ++it) {
    Eigen::MatrixXd J(n, 2);
    Eigen::VectorXd r(n);
    const Eigen::Vector3d q(x.x(), x.y(), p.gd_height_m);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d diff = q - t[static_cast<size_t>(i)]->waypoint_m;
      const double rho = std::max(diff.norm(), 1e-9);
      r(i) = rho - t[static_cast<size_t>(i)]->slant_m;
      J(i, 0) = diff.x() / rho;
      J(i, 1) = diff.y() / rho;
    }
    const Vec2 step = (J.transpose() * J).ldlt().solve(-J.transpose() * r);
    if (!step.allFinite()) break;
    const double c0 = r.squaredNorm();
    double alpha = 1;
    bool ok = false;
    for (int k = 0; k < 30; ++k, alpha /= 2) {
      if (cost(x + alpha * step) <= c0) {
        ok = true;
        break;
      }
    }
    if (!ok) break;
    x += alpha * step;
    if ((alpha * step).norm() < p.tolerance_m) break;
  }
  if (!x.allFinite()) return std::nullopt;
  return x;
}

double eps_d_of(std::initializer_list<const Measurement*> ms, const AlgorithmParams& p) {
  double e = 0;
  for (const Measurement* m : ms)
    e = std::max(e, ground_error_bound_m(m->waypoint_m.z() - p.gd_height_m, m->ground_m, p));
  return e;
}

// Angle between the lines p-a and p-b, folded into [0, pi/2].
double line_angle_rad(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 u = a - p, v = b - p;
  double t = std::abs(std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v)));  // [0, pi]
  return std::min(t, kPi - t);
}

Estimate estimate_at(const Vec2& x, size_t used, double bound_m) {
  Estimate e;
  e.xy_m = x;
  e.measurements_used = used;
  e.bound_m = bound_m;
  return e;
}

// Trilateration of a triple with the paper's bound.
Result trilaterate_triple(const std::array<const Measurement*, 3>& t, const AlgorithmParams& p,
                          size_t usable_n) {
  if (triangle_min_angle_rad(xy(t[0]), xy(t[1]), xy(t[2])) < kMinTriangleAngle_rad)
    return NotLocalized{"degenerate geometry: the selected triple is (nearly) collinear", usable_n};
  const auto x = trilaterate({t[0], t[1], t[2]}, p);
  if (!x) return NotLocalized{"diverged: trilateration of the triple failed", usable_n};
  const double beta = min_line_angle_rad(*x, xy(t[0]), xy(t[1]), xy(t[2]));
  if (beta <= 0) return NotLocalized{"degenerate geometry: minimum angle 0 at the estimate", usable_n};
  Estimate e = estimate_at(*x, 3, eps_d_of({t[0], t[1], t[2]}, p) / std::sin(beta / 2));
  return e;
}

bool meets_beta(const Vec2& around, const Measurement* a, const Measurement* b,
                const Measurement* c, const AlgorithmParams& p) {
  if (p.min_angle_deg <= 0) return true;
  return min_line_angle_rad(around, xy(a), xy(b), xy(c)) >= p.min_angle_deg * kPi / 180;
}

// A coarse position from the measurements alone: lsq over every usable one.
std::optional<Vec2> coarse(std::span<const Measurement> measurements, const AlgorithmParams& p,
                           std::string* why) {
  const Result r = lsq(measurements, p);
  if (const auto* e = std::get_if<Estimate>(&r)) return e->xy_m;
  if (why) *why = std::get<NotLocalized>(r).reason;
  return std::nullopt;
}

NotLocalized no_coarse(const std::string& why, size_t n) {
  return NotLocalized{("coarse estimate: " + why).substr(0, 127), n};
}

// SCAN's triple: the crossings of one scan and a waypoint at distance d on another segment.
struct Triple {
  std::array<const Measurement*, 3> t{};
  bool found = false;
};

Triple scan_triple(const std::vector<Ms>& segs, const std::vector<Crossing>& cs,
                   const std::optional<Vec2>& around, const AlgorithmParams& p) {
  Triple out;
  for (const Crossing& c : cs) {
    // The other segments in order of closeness (in flight order) to the scan: adjacent first.
    std::vector<size_t> others;
    for (size_t s = 0; s < segs.size(); ++s)
      if (s != c.segment) others.push_back(s);
    std::stable_sort(others.begin(), others.end(), [&](size_t a, size_t b) {
      const auto da = a > c.segment ? a - c.segment : c.segment - a;
      const auto db = b > c.segment ? b - c.segment : c.segment - b;
      return da < db;
    });
    for (size_t s : others) {
      for (const Measurement* m : at_distance(segs[s], p)) {
        if (triangle_min_angle_rad(xy(c.a1), xy(c.a2), xy(m)) < kMinTriangleAngle_rad) continue;
        if (around && !meets_beta(*around, c.a1, c.a2, m, p)) continue;
        out.t = {c.a1, c.a2, m};
        out.found = true;
        return out;
      }
    }
  }
  return out;
}

std::optional<std::array<Vec2, 2>> intersect(const Vec2& c1, double r1, const Vec2& c2, double r2,
                                             bool* touched = nullptr) {
  const double L = (c2 - c1).norm();
  if (L <= 1e-9) return std::nullopt;
  const Vec2 u = (c2 - c1) / L, n(-u.y(), u.x());
  const double a = (r1 * r1 - r2 * r2 + L * L) / (2 * L);
  const double h2 = r1 * r1 - a * a;
  if (touched) *touched = h2 < 0;
  const double h = std::sqrt(std::max(0.0, h2));
  return std::array<Vec2, 2>{c1 + a * u + h * n, c1 + a * u - h * n};
}

// Of two mirrored candidates, the one a waypoint off the scan line confirms: for every usable
// measurement not on the scan, the misfit | |c - W'| - d_W | of each candidate; the most decisive
// one (largest misfit difference) picks. nullopt when none tells them apart by 3 eps_d.
std::optional<size_t> disambiguate(const std::array<Vec2, 2>& cand, const Ms& ms, size_t segment,
                                   const std::vector<Ms>& segs, const AlgorithmParams& p,
                                   const Measurement** used) {
  const Ms& own = segs[segment];
  double best = 0;
  std::optional<size_t> pick;
  for (const Measurement* m : ms) {
    if (std::find(own.begin(), own.end(), m) != own.end()) continue;
    const double r0 = std::abs((cand[0] - xy(m)).norm() - m->ground_m);
    const double r1 = std::abs((cand[1] - xy(m)).norm() - m->ground_m);
    const double gap = std::abs(r0 - r1);
    if (gap > best) {
      best = gap;
      pick = r0 < r1 ? 0 : 1;
      if (used) *used = m;
    }
  }
  if (!pick || !*used || best < 3 * eps_d_of({*used}, p)) return std::nullopt;
  return pick;
}

// Centre of the intersection area on side `side` (+1 / -1 of the scan direction a1 -> a2): the
// mean of the pairwise circle intersections that satisfy every constraint (within tol).
struct Circle {
  Vec2 c;
  double r;
};
struct Constraint {
  Vec2 c;
  double r_min, r_max;
};

std::optional<Vec2> area_centre(const std::vector<Circle>& circles,
                                const std::vector<Constraint>& cons, const Vec2& a1,
                                const Vec2& a2, int side, double tol) {
  const Vec2 dir = (a2 - a1).normalized();
  Vec2 sum = Vec2::Zero();
  int n = 0;
  for (size_t i = 0; i < circles.size(); ++i) {
    for (size_t j = i + 1; j < circles.size(); ++j) {
      const auto pts = intersect(circles[i].c, circles[i].r, circles[j].c, circles[j].r);
      if (!pts) continue;
      for (const Vec2& q : *pts) {
        const Vec2 rel = q - a1;
        const double cross = dir.x() * rel.y() - dir.y() * rel.x();
        if (cross * side < -tol) continue;
        bool ok = true;
        for (const Constraint& k : cons) {
          const double dist = (q - k.c).norm();
          if (dist < k.r_min - tol || dist > k.r_max + tol) ok = false;
        }
        if (ok) {
          sum += q;
          ++n;
        }
      }
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

enum class AreaKind { kCircles, kAnnuli };

Result intersection_area(std::span<const Measurement> measurements, const AlgorithmParams& p,
                         AreaKind kind) {
  const Usable u = usable(measurements, p);
  if (u.ms.size() < 3) return too_few(u, 3, p);
  const auto segs = segments(u.ms);
  if (segs.size() < 2) return NotLocalized{"degenerate geometry: heard from one scan only", u.ms.size()};
  const auto cs = crossings(segs, p, true);
  if (cs.empty())
    return NotLocalized{format("insufficient: no scan enters and leaves ground distance %.1f m",
                               p.target_ground_m),
                        u.ms.size()};
  const double d = p.target_ground_m;
  for (const Crossing& c : cs) {
    const Vec2 a1 = xy(c.a1), a2 = xy(c.a2);
    // Iw: the waypoint spacing at the crossings.
    double iw = 0;
    int k = 0;
    if (c.a0) { iw += (xy(c.a0) - a1).norm(); ++k; }
    if (c.a3) { iw += (xy(c.a3) - a2).norm(); ++k; }
    iw = k ? iw / k : 1.0;
    std::vector<Circle> circles;
    std::vector<Constraint> cons;
    if (kind == AreaKind::kCircles) {
      circles = {{a1, d}, {a2, d}};
      cons = {{a1, 0, d}, {a2, 0, d}};
      if (c.a0) {
        circles.push_back({xy(c.a0), d});
        cons.push_back({xy(c.a0), d, 1e12});
      }
      if (c.a3) {
        circles.push_back({xy(c.a3), d});
        cons.push_back({xy(c.a3), d, 1e12});
      }
    } else {
      const double inner = std::max(0.0, d - iw);
      circles = {{a1, d}, {a2, d}};
      if (inner > 0) {
        circles.push_back({a1, inner});
        circles.push_back({a2, inner});
      }
      cons = {{a1, inner, d}, {a2, inner, d}};
    }
    std::array<Vec2, 2> cand;
    bool ok = true;
    for (int s = 0; s < 2 && ok; ++s) {
      const auto centre = area_centre(circles, cons, a1, a2, s == 0 ? 1 : -1, 1e-6 * d + 1e-9);
      if (!centre) ok = false;
      else cand[static_cast<size_t>(s)] = *centre;
    }
    if (!ok) continue;
    const Measurement* third = nullptr;
    const auto pick = disambiguate(cand, u.ms, c.segment, segs, p, &third);
    if (!pick) continue;
    const Vec2 x = cand[*pick];
    const double beta = 2 * line_angle_rad(x, a1, a2);  // the angle between the circles' normals
    const double eps = eps_d_of({c.a1, c.a2}, p) + iw;
    const double s = std::sin(std::max(beta, 1e-6) / 2);
    size_t used = 2 + (c.a0 ? 1 : 0) + (c.a3 ? 1 : 0) + 1;
    return estimate_at(x, used, eps / s);
  }
  return NotLocalized{"degenerate geometry: no scan's intersection areas could be told apart",
                      u.ms.size()};
}

}  // namespace

double ground_error_bound_m(double h_m, double d_m, const AlgorithmParams& p) {
  if (!(d_m > 0)) return std::numeric_limits<double>::infinity();
  const double r = std::abs(h_m) / d_m;
  return p.gamma_d_m + r * p.gamma_h_m + p.eps_s_m * std::sqrt(1 + r * r);
}

double min_line_angle_rad(const Vec2& p, const Vec2& w1, const Vec2& w2, const Vec2& w3) {
  std::array<double, 3> th{};
  const std::array<Vec2, 3> w{w1, w2, w3};
  for (size_t i = 0; i < 3; ++i) {
    const Vec2 v = w[i] - p;
    double t = std::atan2(v.y(), v.x());
    t = std::fmod(t + kPi, kPi);  // a line's direction, [0, pi)
    th[i] = t;
  }
  std::sort(th.begin(), th.end());
  return std::min({th[1] - th[0], th[2] - th[1], kPi - (th[2] - th[0])});
}

Result scan(std::span<const Measurement> measurements, const AlgorithmParams& p) {
  const Usable u = usable(measurements, p);
  if (u.ms.size() < 3) return too_few(u, 3, p);
  const auto segs = segments(u.ms);
  if (segs.size() < 2) return NotLocalized{"degenerate geometry: heard from one scan only", u.ms.size()};
  std::optional<Vec2> around;
  if (p.min_angle_deg > 0) {
    std::string why;
    around = coarse(measurements, p, &why);
    if (!around) return no_coarse(why, u.ms.size());
  }
  const Triple t = scan_triple(segs, crossings(segs, p), around, p);
  if (!t.found)
    return NotLocalized{format("insufficient: no non-collinear triple at ground distance %.1f +- "
                               "%.1f m on two scans",
                               p.target_ground_m, p.ground_tolerance_m),
                        u.ms.size()};
  return trilaterate_triple(t.t, p, u.ms.size());
}

Result omni(std::span<const Measurement> measurements, const AlgorithmParams& p) {
  const Usable u = usable(measurements, p);
  if (u.ms.size() < 3) return too_few(u, 3, p);
  const auto segs = segments(u.ms);
  if (segs.size() < 2) return NotLocalized{"degenerate geometry: heard from one scan only", u.ms.size()};
  // First trilateration: SCAN's triple when there is one, else every measurement (lsq).
  std::optional<Vec2> first;
  const Triple t0 = scan_triple(segs, crossings(segs, p), std::nullopt, p);
  if (t0.found) {
    const Result r0 = trilaterate_triple(t0.t, p, 0);
    if (const auto* e = std::get_if<Estimate>(&r0)) first = e->xy_m;
  }
  if (!first) {
    std::string why;
    first = coarse(measurements, p, &why);
    if (!first) return no_coarse(why, u.ms.size());
  }
  // Candidates around the first estimate: per 10-degree sector, the waypoint whose ground distance
  // is nearest the target d (>= d_min); then the triple whose minimum angle is largest (closest to 60 degrees) among those whose
  // triangle has no angle below 10 degrees.
  constexpr int kSectors = 36;
  std::array<const Measurement*, kSectors> rep{};
  for (const Measurement* m : u.ms) {
    const Vec2 v = xy(m) - *first;
    const double a = std::atan2(v.y(), v.x()) + kPi;  // [0, 2 pi]
    const int s = std::min(kSectors - 1, static_cast<int>(a / (2 * kPi) * kSectors));
    const auto k = static_cast<size_t>(s);
    // Nearest to the target d: E_d is already small there (d >= h), long ranges are the ones
    // NLoS biases, and near waypoints of a sector are flown close in time (similar GPS drift).
    if (!rep[k] || std::abs(m->ground_m - p.target_ground_m) <
                       std::abs(rep[k]->ground_m - p.target_ground_m))
      rep[k] = m;
  }
  std::vector<const Measurement*> cand;
  for (const Measurement* m : rep)
    if (m) cand.push_back(m);
  std::array<const Measurement*, 3> best{};
  double best_beta = -1, best_d = 0;
  for (size_t i = 0; i < cand.size(); ++i)
    for (size_t j = i + 1; j < cand.size(); ++j)
      for (size_t k = j + 1; k < cand.size(); ++k) {
        // A flat triangle has a mirror solution whatever its angles at P: skip it.
        if (triangle_min_angle_rad(xy(cand[i]), xy(cand[j]), xy(cand[k])) < kOmniTriangle_rad)
          continue;
        const double b = min_line_angle_rad(*first, xy(cand[i]), xy(cand[j]), xy(cand[k]));
        const double dsum = cand[i]->ground_m + cand[j]->ground_m + cand[k]->ground_m;
        if (b > best_beta + 1e-9 || (std::abs(b - best_beta) <= 1e-9 && dsum > best_d)) {
          best_beta = b;
          best_d = dsum;
          best = {cand[i], cand[j], cand[k]};
        }
      }
  if (best_beta < 0)
    return NotLocalized{"insufficient: fewer than three directions around the first estimate",
                        u.ms.size()};
  if (p.min_angle_deg > 0 && best_beta < p.min_angle_deg * kPi / 180)
    return NotLocalized{format("degenerate geometry: best minimum angle %.1f deg < beta %.1f deg",
                               best_beta * 180 / kPi, p.min_angle_deg),
                        u.ms.size()};
  return trilaterate_triple(best, p, u.ms.size());
}

Result drbc(std::span<const Measurement> measurements, const AlgorithmParams& p) {
  const Usable u = usable(measurements, p);
  if (u.ms.size() < 3) return too_few(u, 3, p);
  const auto segs = segments(u.ms);
  if (segs.size() < 2) return NotLocalized{"degenerate geometry: heard from one scan only", u.ms.size()};
  const auto cs = crossings(segs, p);
  if (cs.empty())
    return NotLocalized{format("insufficient: no scan crosses ground distance %.1f +- %.1f m",
                               p.target_ground_m, p.ground_tolerance_m),
                        u.ms.size()};
  for (const Crossing& c : cs) {
    // The circles of the measured ground distances d1, d2 (not the target d).
    const auto pts = intersect(xy(c.a1), c.a1->ground_m, xy(c.a2), c.a2->ground_m);
    if (!pts) continue;
    const Measurement* third = nullptr;
    const auto pick = disambiguate(*pts, u.ms, c.segment, segs, p, &third);
    if (!pick) continue;
    const Vec2 x = (*pts)[*pick];
    const double beta = 2 * line_angle_rad(x, xy(c.a1), xy(c.a2));
    const double s = std::sin(std::max(beta, 1e-6) / 2);
    return estimate_at(x, 3, eps_d_of({c.a1, c.a2}, p) / s);
  }
  return NotLocalized{"degenerate geometry: no third waypoint tells the mirror candidates apart",
                      u.ms.size()};
}

Result drf(std::span<const Measurement> measurements, const AlgorithmParams& p) {
  const Usable u = usable(measurements, p);
  if (u.ms.size() < 3) return too_few(u, 3, p);
  const auto segs = segments(u.ms);
  if (segs.size() < 2) return NotLocalized{"degenerate geometry: heard from one scan only", u.ms.size()};
  std::optional<Vec2> around;
  if (p.min_angle_deg > 0) {
    std::string why;
    around = coarse(measurements, p, &why);
    if (!around) return no_coarse(why, u.ms.size());
  }
  const auto cs = crossings(segs, p);
  for (const Crossing& c : cs) {
    // The third endpoint: a waypoint at distance d on another segment, the best triangle.
    const Measurement* a3 = nullptr;
    double best = 0;
    for (size_t s = 0; s < segs.size(); ++s) {
      if (s == c.segment) continue;
      for (const Measurement* m : at_distance(segs[s], p)) {
        if (around && !meets_beta(*around, c.a1, c.a2, m, p)) continue;
        const double a = triangle_min_angle_rad(xy(c.a1), xy(c.a2), xy(m));
        if (a > best) {
          best = a;
          a3 = m;
        }
      }
    }
    if (!a3 || best < kMinTriangleAngle_rad) continue;
    // Circumcentre: the perpendicular bisectors of A1A2 and A1A3 meet at the GD.
    const Vec2 a = xy(c.a1), b = xy(c.a2), q = xy(a3);
    Eigen::Matrix2d M;
    M.row(0) = (b - a).transpose();
    M.row(1) = (q - a).transpose();
    const Vec2 rhs(0.5 * (b.squaredNorm() - a.squaredNorm()),
                   0.5 * (q.squaredNorm() - a.squaredNorm()));
    const Vec2 x = M.fullPivLu().solve(rhs);
    if (!x.allFinite()) continue;
    const double beta = min_line_angle_rad(x, a, b, q);
    const double eps = eps_d_of({c.a1, c.a2, a3}, p) + p.ground_tolerance_m;
    return estimate_at(x, 3, eps / std::sin(std::max(beta, 1e-6) / 2));
  }
  return NotLocalized{format("insufficient: no non-collinear triple at ground distance %.1f +- "
                             "%.1f m on two scans",
                             p.target_ground_m, p.ground_tolerance_m),
                      u.ms.size()};
}

Result ioc(std::span<const Measurement> measurements, const AlgorithmParams& p) {
  return intersection_area(measurements, p, AreaKind::kCircles);
}

Result ioa(std::span<const Measurement> measurements, const AlgorithmParams& p) {
  return intersection_area(measurements, p, AreaKind::kAnnuli);
}

}  // namespace uavloc::localization
