// The steady-state test of the run loop (time.steady_tolerance), judged on a window of outputs
// rather than on two consecutive ones, so that noise in the kinetic energy does not decide when a
// run stops and a run stops at the same time whatever happened to the last sample.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <deque>

namespace sph::app {

// The kinetic energy KE at the last K samples (t_i, KE_i), the drift rate over them:
//   rate = max(|a|, max_i |KE_i - (b + a t_i)| / (T/2)) / mean(KE),
// with a, b the least-squares line through the window and T its span. The slope says how fast the
// energy drifts, the largest departure from the line (as a change over half the window) catches an
// oscillation that the line averages out; the run is steady once rate < tolerance.
class SteadyWindow {
 public:
  static constexpr std::size_t kSamples = 5;  // K

  // Adds a sample; the drift rate once the window is full, else a negative number.
  double add(double t, double ke) {
    samples_.push_back({t, ke});
    if (samples_.size() > kSamples) samples_.pop_front();
    return samples_.size() < kSamples ? -1 : rate();
  }
  std::size_t size() const { return samples_.size(); }

 private:
  struct Sample {
    double t, ke;
  };
  double rate() const {
    const double k = static_cast<double>(samples_.size());
    double mt = 0, me = 0;
    for (const auto& s : samples_) mt += s.t / k, me += s.ke / k;
    double stt = 0, ste = 0;
    for (const auto& s : samples_) stt += (s.t - mt) * (s.t - mt), ste += (s.t - mt) * (s.ke - me);
    const double span = samples_.back().t - samples_.front().t;
    if (!(stt > 0 && span > 0)) return INFINITY;
    const double slope = ste / stt;
    double departure = 0;
    for (const auto& s : samples_)
      departure = std::max(departure, std::abs(s.ke - (me + slope * (s.t - mt))));
    return std::max(std::abs(slope), departure / (span / 2)) / std::max(std::abs(me), 1e-300);
  }
  std::deque<Sample> samples_;
};

}  // namespace sph::app
