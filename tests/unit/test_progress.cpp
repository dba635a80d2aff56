// The progress display's formatting (app/progress.hpp, header-only): ETA, rate, bar, and the plain
// and terminal lines from a given reading.
#include "app/progress.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace sph::app {
namespace {

TEST(Progress, EtaIsSecondsThenMinutesAndSecondsThenHoursAndMinutes) {
  EXPECT_EQ(format_eta(0), "0s");
  EXPECT_EQ(format_eta(12.4), "12s");
  EXPECT_EQ(format_eta(59.4), "59s");
  EXPECT_EQ(format_eta(59.6), "1m00s");
  EXPECT_EQ(format_eta(185), "3m05s");
  EXPECT_EQ(format_eta(3599.4), "59m59s");
  EXPECT_EQ(format_eta(3599.6), "1h00m");
  EXPECT_EQ(format_eta(3725), "1h02m");
  EXPECT_EQ(format_eta(100 * 3600 + 7 * 60), "100h07m");
  EXPECT_EQ(format_eta(NAN), "--");
  EXPECT_EQ(format_eta(INFINITY), "--");
  EXPECT_EQ(format_eta(-1), "--");
}

TEST(Progress, RateIsWholeFromAHundredAndThreeDigitsBelow) {
  EXPECT_EQ(format_rate(12345.6), "12346");
  EXPECT_EQ(format_rate(310.2), "310");
  EXPECT_EQ(format_rate(12.54), "12.5");
  EXPECT_EQ(format_rate(0.5234), "0.523");
  EXPECT_EQ(format_rate(0), "0");
  EXPECT_EQ(format_rate(NAN), "--");
}

TEST(Progress, BarFillsWholeCellsReached) {
  EXPECT_EQ(progress_bar(0, 4), "[----]");
  EXPECT_EQ(progress_bar(0.249, 4), "[----]");
  EXPECT_EQ(progress_bar(0.25, 4), "[#---]");
  EXPECT_EQ(progress_bar(0.5, 10), "[#####-----]");
  EXPECT_EQ(progress_bar(0.3, 10), "[###-------]");  // 0.3 * 10 is 2.9999999999999996
  EXPECT_EQ(progress_bar(1, 4), "[####]");
  EXPECT_EQ(progress_bar(1.5, 4), "[####]");
  EXPECT_EQ(progress_bar(-1, 4), "[----]");
  EXPECT_EQ(progress_bar(NAN, 3), "[---]");
  EXPECT_EQ(progress_bar(0.5, 0), "");
  EXPECT_EQ(progress_bar(0.5, 30).size(), 32u);
}

TEST(Progress, SampleRatesCountFromTheStartOrTheRestart) {
  // 1000 steps to t = 5 of 20 in 10 s: 100 steps/s, 0.5 time units/s, 30 s to go.
  const auto s = progress_sample(1000, 5, 0.005, 20, 0, 0, 10);
  EXPECT_EQ(s.step, 1000);
  EXPECT_DOUBLE_EQ(s.fraction, 0.25);
  EXPECT_DOUBLE_EQ(s.steps_per_second, 100);
  EXPECT_DOUBLE_EQ(s.eta_seconds, 30);
  // Restarted at step 500, t = 2.5: 500 steps and 2.5 time units in 10 s.
  const auto r = progress_sample(1000, 5, 0.005, 20, 500, 2.5, 10);
  EXPECT_DOUBLE_EQ(r.fraction, 0.25);
  EXPECT_DOUBLE_EQ(r.steps_per_second, 50);
  EXPECT_DOUBLE_EQ(r.eta_seconds, 60);
  // Nothing yet: no rate, no ETA.
  const auto z = progress_sample(0, 0, 0, 20, 0, 0, 0);
  EXPECT_EQ(z.steps_per_second, 0);
  EXPECT_TRUE(std::isnan(z.eta_seconds));
  // Past the end (a last step landing a rounding error beyond): 100 %, nothing to go.
  const auto e = progress_sample(10, 20.000000001, 2, 20, 0, 0, 1);
  EXPECT_DOUBLE_EQ(e.fraction, 1);
  EXPECT_DOUBLE_EQ(e.eta_seconds, 0);
}

TEST(Progress, PlainLineHasOneStableFormat) {
  EXPECT_EQ(plain_progress_line(progress_sample(1000, 5, 0.005, 20, 0, 0, 10)),
            "sph: step 1000 t = 5 (25.0 %) dt = 0.005 100 steps/s ETA 30 s");
  EXPECT_EQ(plain_progress_line(progress_sample(123456, 7.123456, 1.23456e-5, 10, 0, 0, 4000)),
            "sph: step 123456 t = 7.1235 (71.2 %) dt = 1.23e-05 30.9 steps/s ETA 1615 s");
  EXPECT_EQ(plain_progress_line(progress_sample(0, 0, 0, 20, 0, 0, 0)),
            "sph: step 0 t = 0 (0.0 %) dt = 0 0 steps/s ETA -- s");
}

TEST(Progress, TerminalLineIsBarThenFiguresWithinTheWidth) {
  const auto s = progress_sample(1805, 9.04, 0.005, 20, 0, 0, 1805 / 310.0);
  const std::string figures = terminal_figures(s);
  EXPECT_EQ(figures, " 45.2 %  step 1805  t = 9.04  dt = 0.005  310 steps/s  ETA 7s");
  // Wide: the widest bar.
  EXPECT_EQ(terminal_progress_line(s, 200), progress_bar(0.452, 30) + " " + figures);
  EXPECT_EQ(terminal_bar_width(200, figures.size()), kProgressBarMaxWidth);
  // 80 columns: the bar takes what is left of 79 characters.
  const std::string at80 = terminal_progress_line(s, 80);
  EXPECT_EQ(at80.size(), 79u);
  EXPECT_EQ(at80, progress_bar(0.452, 79 - 3 - static_cast<int>(figures.size())) + " " + figures);
  // A narrower bar when asked for one.
  EXPECT_EQ(terminal_progress_line(s, 200, 10), progress_bar(0.452, 10) + " " + figures);
  // Too narrow for a bar of 5: no bar, the figures cut to fit.
  const std::string narrow = terminal_progress_line(s, 40);
  EXPECT_EQ(narrow, figures.substr(1, 39));
  EXPECT_EQ(terminal_progress_line(s, 1), "");
  // Unknown ETA.
  EXPECT_NE(terminal_figures(progress_sample(0, 0, 0, 20, 0, 0, 0)).find("ETA --"),
            std::string::npos);
}

}  // namespace
}  // namespace sph::app
