#include "core/shield_plans.h"

namespace uavcr::shield_internal {

void PlanStore::Fly(int p, const UavState& start, const FlightLimits& limits, int from,
                    int common) {
  if (from < 0 || !flown(from)) common = 0;
  const FlightCommand* c = cmd(p);
  int settle = slots_ - 1;
  while (settle > 0 && c[settle - 1] == c[slots_ - 1]) --settle;
  settle_[p] = settle;
  flown_[p] = 1;
  double max_speed = start.speed_mps;
  bool linear = true;
  for (int j = 0; j < slots_; ++j) {
    max_speed = std::max(max_speed, c[j].speed_mps);
    linear = linear && !c[j].vertical_speed_mps.has_value();
  }
  speed_[p] = max_speed;
  vertical_linear_[p] = linear ? 1 : 0;
  alt_[p] = start.alt_m;
  vs_[p] = start.vertical_speed_mps;
  FlightPathEval* seg = &seg_[static_cast<size_t>(p) * SegStride()];
  int* owner = &seg_owner_[static_cast<size_t>(p) * SegStride()];
  FlightPathEval* tail = &tail_[static_cast<size_t>(p) * slots_];
  Eigen::Vector2d* pos = &position_[static_cast<size_t>(p) * samples_];
  double* alt = &altitude_[static_cast<size_t>(p) * samples_];
  UavState state = start;
  for (int j = 0; j < slots_; ++j) {
    pos[j] = state.position();
    alt[j] = state.alt_m;
    const bool shared = j < common;
    if (j + 1 < slots_) {
      seg[j] = shared ? this->seg(from, j) : FlightPathEval(PlanFlight(state, c[j], limits, dt_s_));
      owner[j] = shared ? seg_owner(from, j) : p;
    }
    if (j >= settle) {
      if (shared && j >= settle_[from]) {
        tail[j] = this->tail(from, j);
      } else {
        const FlightPath flown = PlanFlight(state, c[j], limits, horizon_s_ - j * dt_s_);
        tail[j] = j + 1 < slots_ ? FlightPathEval(flown, seg[j]) : FlightPathEval(flown);
      }
    }
    if (j + 1 < slots_) state = EndState(state, seg[j]);
  }
  // Samples at decision times are the pieces' end states; beyond, along the last tail.
  const double t_last = (slots_ - 1) * dt_s_;
  const FlightPathEval& last = tail[slots_ - 1];
  for (int k = slots_; k < samples_; ++k) {
    const double t = SampleTime(k) - t_last;
    pos[k] = last.At(t);
    alt[k] = last.AltAt(t);
  }
  // Between samples tau apart a UAV strays at most v tau / 2 from the chord joining them
  // (it is within v (t - t_k) of one end and v (t_k+1 - t) of the other), so the samples'
  // box grown by that holds the whole flight.
  Eigen::Vector2d lo = pos[0], hi = pos[0];
  for (int k = 1; k < samples_; ++k) {
    lo = lo.cwiseMin(pos[k]);
    hi = hi.cwiseMax(pos[k]);
  }
  const double grow = 0.5 * max_speed * dt_s_ + kBoundSlackM;
  box_lo_[p] = lo.array() - grow;
  box_hi_[p] = hi.array() + grow;
}

Outcome PlanPassage(const PlanStore& a, int pa, const PlanStore& b, int pb,
                    const SeparationParams& sep, double cap_m, const SegMemoView* memo) {
  const int m = std::max(a.settle(pa), b.settle(pb));
  const Eigen::Vector2d* x = a.positions(pa);
  const Eigen::Vector2d* y = b.positions(pb);
  const double speed = a.speed_mps(pa) + b.speed_mps(pb);
  double d[kMaxSamples];
  for (int k = 0; k < a.samples(); ++k) d[k] = (x[k] - y[k]).norm();
  // Samples k0..k1 bound the pieces between them.
  const auto floor_m = [&](int k0, int k1) {
    double lower = kInf;
    for (int k = k0; k < k1; ++k) {
      const double tau = a.SampleTime(k + 1) - a.SampleTime(k);
      lower = std::min(lower, 0.5 * (d[k] + d[k + 1] - speed * tau));
    }
    return lower - kBoundSlackM;
  };
  Outcome o;
  for (int j = 0; j < m; ++j) {
    const double f = floor_m(j, j + 1);
    if (f >= cap_m) {
      o.min_m = std::min(o.min_m, f);
    } else if (memo == nullptr) {
      Merge(PassPair(a.seg(pa, j), b.seg(pb, j), sep, cap_m), &o);
    } else {
      SegMemo& e = memo->At(a, pa, b, pb, j);
      if (e.stamp != memo->stamp) {
        e.piece = Outcome{};
        Merge(PassPair(a.seg(pa, j), b.seg(pb, j), sep, cap_m), &e.piece);
        e.stamp = memo->stamp;
      }
      o.min_m = std::min(o.min_m, e.piece.min_m);
      o.violations = (o.violations > 0 || e.piece.violations > 0) ? 1 : 0;
    }
  }
  const double f = floor_m(m, a.samples() - 1);
  if (f >= cap_m) {
    o.min_m = std::min(o.min_m, f);
  } else {
    Merge(PassPair(a.tail(pa, m), b.tail(pb, m), sep, cap_m), &o);
  }
  return o;
}

Bounds PairBounds(const PlanStore& a, int pa, const PlanStore& b, int pb,
                  const SeparationParams& sep) {
  const double half_height_m = sep.half_height_m;
  const Eigen::Vector2d* x = a.positions(pa);
  const Eigen::Vector2d* y = b.positions(pb);
  const double speed = a.speed_mps(pa) + b.speed_mps(pb);
  const double dalt = b.alt_m(pb) - a.alt_m(pa);
  const double dvs = b.vertical_speed_mps(pb) - a.vertical_speed_mps(pa);
  // A plan with a vertical command climbs or levels off: its sampled altitudes then.
  const bool linear = a.vertical_linear(pa) && b.vertical_linear(pb);
  const double* za = a.altitudes(pa);
  const double* zb = b.altitudes(pb);
  Bounds out;
  double d_prev = 0.0;
  bool inside_now = false;
  for (int k = 0; k < a.samples(); ++k) {
    const double t = a.SampleTime(k);
    const double d = (x[k] - y[k]).norm();
    const double gap = linear ? dalt + dvs * t : zb[k] - za[k];
    if (std::abs(gap) < half_height_m) {
      out.upper_m = std::min(out.upper_m, d);
      if (k == 0) inside_now = d < sep.radius_m;
    }
    if (k > 0) {
      const double tau = t - a.SampleTime(k - 1);
      out.lower_m = std::min(out.lower_m, 0.5 * (d_prev + d - speed * tau));
    }
    d_prev = d;
  }
  // Rounding: sample positions and PassPair's evaluate the same motion along other pieces.
  out.lower_m -= kBoundSlackM;
  out.upper_m += kBoundSlackM;
  if (!inside_now && out.upper_m < sep.radius_m - 2.0 * kArcDistanceTolM) {
    out.certain_violations = 1;
  }
  return out;
}

}  // namespace uavcr::shield_internal
