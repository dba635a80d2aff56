// The steady-state test (time.steady_tolerance): the kinetic energy's drift over a window of K
// outputs. An oscillating history, which the old test (|KE_n - KE_{n-1}| / (KE dt_out) between two
// consecutive outputs) stopped as soon as two outputs happened to agree, must not stop; a steady
// one must, and exactly when the window is full.
#include "app/steady_state.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace sph::app {
namespace {

constexpr double kTolerance = 1e-3;

// The first sample index at which the test stops, or -1.
int stop_index(const std::vector<double>& ke) {
  SteadyWindow w;
  for (std::size_t i = 0; i < ke.size(); ++i) {
    const double rate = w.add(static_cast<double>(i), ke[i]);
    if (rate >= 0 && rate < kTolerance) return static_cast<int>(i);
  }
  return -1;
}

// The test this one replaced: the change between consecutive outputs (interval 1).
int old_stop_index(const std::vector<double>& ke) {
  for (std::size_t i = 1; i < ke.size(); ++i)
    if (std::abs(ke[i] - ke[i - 1]) / ke[i] < kTolerance) return static_cast<int>(i);
  return -1;
}

TEST(SteadyState, AnOscillatingEnergyDoesNotStop) {
  // Period of four outputs: 1.0, 1.1, 1.1, 1.0, 1.0, 1.1, ... (two equal outputs in a row).
  std::vector<double> ke;
  for (int i = 0; i < 40; ++i) ke.push_back((i + 1) % 4 < 2 ? 1.0 : 1.1);
  EXPECT_EQ(old_stop_index(ke), 2) << "the old test stopped at the first pair of equal outputs";
  EXPECT_EQ(stop_index(ke), -1);
}

TEST(SteadyState, ASymmetricPeakIsNotSteady) {
  // A slow oscillation whose crest fills the window: the least-squares slope is zero there.
  std::vector<double> ke;
  for (int i = 0; i < 40; ++i) ke.push_back(1 + 0.1 * std::cos(2 * M_PI * (i - 2) / 16.0));
  EXPECT_EQ(stop_index(ke), -1);
}

TEST(SteadyState, ASteadyEnergyStopsOnceTheWindowIsFull) {
  // Relaxing towards 1 with small noise: the drift is far below the tolerance from the start.
  std::vector<double> ke;
  for (int i = 0; i < 20; ++i) ke.push_back(1 + 1e-4 * std::exp(-i / 10.0) + 1e-6 * (i % 2));
  EXPECT_EQ(stop_index(ke), static_cast<int>(SteadyWindow::kSamples) - 1);
}

TEST(SteadyState, ADecayStopsWhenItsRateFallsBelowTheTolerance) {
  // KE = 1 + e^{-t/tau}: the relative rate e^{-t/tau} / (tau (1 + e^{-t/tau})) crosses 1e-3 near
  // t = tau ln(1/(tau 1e-3)) ~ 46 for tau = 10, output every 1; the window lags by half its span.
  std::vector<double> ke;
  for (int i = 0; i < 200; ++i) ke.push_back(1 + std::exp(-i / 10.0));
  const int stop = stop_index(ke);
  EXPECT_GE(stop, 44);
  EXPECT_LE(stop, 50);
  // Reproducible: a history sampled with tiny noise stops at (almost) the same output.
  std::vector<double> noisy = ke;
  for (std::size_t i = 0; i < noisy.size(); ++i) noisy[i] += 2e-7 * ((i * 7919) % 3 - 1.0);
  EXPECT_LE(std::abs(stop_index(noisy) - stop), 1);
}

}  // namespace
}  // namespace sph::app
