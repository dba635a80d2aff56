// The run loop's contract (app/run_loop.hpp, app/observers.hpp): the order in which observers hear
// of the start, the steps, the output instants and the end; the steps shortened to land on the
// output instants; and the command line's shared parts (app/cli.hpp): exceptions mapped to exit
// statuses, the dimension dispatch.
#include "app/cli.hpp"
#include "app/run_loop.hpp"
#include "cases/schema.hpp"
#include "io/output.hpp"
#include "render/render.hpp"
#include "run_case.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace sph::testing {
namespace {

io::Config damping_case(std::vector<std::string> overrides) {
  return io::Config::load(source_dir() / "cases" / "damping-1d.toml", cases::case_schema(),
                          overrides);
}

// Writes down every event as "start 0", "step 1", "output 1", "finish 5 <reason>".
class Recorder final : public app::RunObserver<1> {
 public:
  void on_start(const Solver<1>& s) override { add("start", s); }
  void on_step(const Solver<1>& s, double) override { add("step", s); }
  void on_output(const Solver<1>& s) override { add("output", s); }
  void on_finish(const Solver<1>& s, const app::RunEnd& end) override {
    add("finish", s);
    events.back() += " " + end.reason;
  }
  std::vector<std::string> events;

 private:
  void add(const char* what, const Solver<1>& s) {
    events.push_back(std::string(what) + " " + std::to_string(s.step_count()));
  }
};

TEST(RunLoop, ObserversHearTheStartTheStepsTheOutputsAndTheEndInOrder) {
  const auto cfg = damping_case({"time.max_steps=4", "output.every=2", "output.interval=0"});
  const auto scene = cases::build_scene<1>(cfg);
  Solver<1> solver(scene.params, scene.particles);
  const app::RunOptions opt;
  const app::RunContext<1> ctx{cfg, scene, opt, fresh_dir("run-loop-order"), false, {}};
  app::OutputInstants instants(cfg, {}, scene.end_time);
  Recorder a, b;
  EXPECT_EQ(app::run_loop<1>(solver, ctx, instants, {&a, &b}), app::kOk);
  const std::vector<std::string> expected{"start 0", "output 0", "step 1",
                                          "step 2",  "output 2", "step 3",
                                          "step 4",  "output 4", "finish 4 time.max_steps reached"};
  EXPECT_EQ(a.events, expected);
  EXPECT_EQ(b.events, expected);
}

TEST(RunLoop, ARestartedRunDoesNotOutputTheStateItStartsFrom) {
  const auto cfg = damping_case({"time.max_steps=3", "output.every=10", "output.interval=0"});
  const auto scene = cases::build_scene<1>(cfg);
  Solver<1> solver(scene.params, scene.particles);
  const app::RunOptions opt;
  const app::RunContext<1> ctx{cfg, scene, opt, fresh_dir("run-loop-restart"), true, {}};
  app::OutputInstants instants(cfg, {}, scene.end_time);
  Recorder r;
  EXPECT_EQ(app::run_loop<1>(solver, ctx, instants, {&r}), app::kOk);
  EXPECT_EQ(r.events, (std::vector<std::string>{"start 0", "step 1", "step 2", "step 3", "output 3",
                                                "finish 3 time.max_steps reached"}));
}

TEST(RunLoop, StepsLandOnTheOutputIntervalAndTheAnalysisInstants) {
  app::OutputInstants instants(damping_case({"output.interval=0.1", "output.every=0"}), {0.25},
                               1.0);
  instants.start(0.0);
  EXPECT_DOUBLE_EQ(instants.clip(0.0, 0.3), 0.1);  // the first multiple of output.interval
  EXPECT_TRUE(instants.due(0.1, 1, 0.1));
  EXPECT_DOUBLE_EQ(instants.clip(0.1, 0.07), 0.07);  // no instant passed
  EXPECT_FALSE(instants.due(0.17, 2, 0.07));
  EXPECT_DOUBLE_EQ(instants.clip(0.17, 0.07), 0.2 - 0.17);
  EXPECT_TRUE(instants.due(0.2, 3, 0.03));
  EXPECT_DOUBLE_EQ(instants.clip(0.2, 0.3), 0.25 - 0.2);  // the analysis' instant comes first
  EXPECT_TRUE(instants.due(0.25, 4, 0.05));
  EXPECT_FALSE(instants.claim(4)) << "the state of step 4 was output";
  EXPECT_TRUE(instants.claim(5));

  app::OutputInstants end_only(damping_case({"output.interval=0", "output.every=0"}), {}, 1.0);
  end_only.start(0.0);
  EXPECT_DOUBLE_EQ(end_only.clip(0.95, 0.3), 1.0 - 0.95);  // the end time
  EXPECT_FALSE(end_only.due(1.0, 7, 0.05));
}

TEST(Cli, GuardedMapsExceptionsToExitStatuses) {
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(app::guarded([] { return app::kBlowUp; }), app::kBlowUp);
  EXPECT_EQ(app::guarded([]() -> int { throw app::CommandError("no such folder"); }),
            app::kBadInput);
  EXPECT_EQ(app::guarded([]() -> int { throw io::CaseError("bad key"); }), app::kBadInput);
  EXPECT_EQ(app::guarded([]() -> int { throw io::IoError("unreadable"); }), app::kBadInput);
  EXPECT_EQ(app::guarded([]() -> int { throw render::RenderError("no context"); },
                         {.render_advice = " (try this)"}),
            app::kInternalError);
  const std::filesystem::filesystem_error fe("listing", std::error_code{});
  EXPECT_EQ(app::guarded([&]() -> int { throw fe; }), app::kInternalError);
  EXPECT_EQ(app::guarded([&]() -> int { throw fe; }, {.filesystem_is_input = true}),
            app::kBadInput);
  EXPECT_EQ(app::guarded([]() -> int { throw std::logic_error("oops"); }), app::kInternalError);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("sph: error: no such folder\n"), std::string::npos) << err;
  EXPECT_NE(err.find("sph: error: rendering failed: no context (try this)\n"), std::string::npos)
      << err;
  EXPECT_NE(err.find("sph: error: internal error: oops\n"), std::string::npos) << err;
}

TEST(Cli, WithDimensionCallsTheInstanceOfTheDimension) {
  for (int d : {1, 2, 3})
    EXPECT_EQ(app::with_dimension(d, [](auto dim) { return decltype(dim)::value; }), d);
}

}  // namespace
}  // namespace sph::testing
