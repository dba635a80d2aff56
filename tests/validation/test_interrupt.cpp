// SIGINT and SIGTERM end `sph run` cleanly after the current step: the real program is started on
// a small cavity, signalled once diagnostics.csv has rows, and must exit with status 4 leaving a
// readable checkpoint.h5 at the step of the last diagnostics row and of summary.csv, from which
// `sph run --restart` continues. In-process: app::request_interrupt() stops app::run the same way,
// a caught signal puts back the default action (a second signal kills), and run() restores the
// handlers it found. Every wait has a time limit; a program that outlives it is killed.
#include "app/interrupt.hpp"
#include "io/checkpoint.hpp"
#include "io/output.hpp"
#include "run_case.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <future>
#include <thread>

extern char** environ;

namespace sph::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kTimeoutSeconds = 60.0;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Complete rows (after the header) of a CSV file being written.
long csv_rows(const fs::path& f) {
  const std::string s = slurp(f);
  const long lines = static_cast<long>(std::count(s.begin(), s.end(), '\n'));
  return std::max(0L, lines - 1);
}

// A 20 x 20 cavity that would run for minutes (time.end = 1000), one diagnostics row per step.
std::vector<std::string> long_cavity_args() {
  return {"--set", "particles.spacing=0.05", "--set", "time.end=1000", "--no-render", "--quiet"};
}

// The `sph` program running as a child, stdin from /dev/null, stdout and stderr into files.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& scratch)
      : out_(scratch / "stdout.txt"), err_(scratch / "stderr.txt") {
    fs::create_directories(scratch);
    std::string error;
    pid_ = spawn_sph(args, out_, err_, {}, error);
    if (pid_ < 0) ADD_FAILURE() << error;
  }
  ~Child() { kill_now(); }  // never leaves a program running behind a failed test

  bool started() const { return pid_ > 0; }
  bool running() {
    poll();
    return pid_ > 0;
  }
  // Waits for the exit; false (after killing it) when it outlives the time limit.
  bool wait(double seconds = kTimeoutSeconds) {
    const auto t0 = Clock::now();
    while (running()) {
      if (since(t0) > seconds) {
        kill_now();
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  }
  void signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  bool exited() const { return WIFEXITED(status_); }
  int exit_status() const { return WIFEXITED(status_) ? WEXITSTATUS(status_) : -1; }
  int term_signal() const { return WIFSIGNALED(status_) ? WTERMSIG(status_) : 0; }
  std::string out() const { return slurp(out_); }
  std::string err() const { return slurp(err_); }

 private:
  void poll() {
    if (pid_ <= 0) return;
    int st = 0;
    const pid_t w = ::waitpid(pid_, &st, WNOHANG);
    if (w == pid_ || (w < 0 && errno == ECHILD)) {
      status_ = st;
      pid_ = -1;
    }
  }
  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status_, 0);
    pid_ = -1;
  }
  fs::path out_, err_;
  pid_t pid_ = -1;
  int status_ = 0;
};

// Waits until `file` has at least `rows` rows while the child runs; false if it ended first or
// the time limit passed.
bool wait_for_rows(Child& c, const fs::path& file, long rows) {
  const auto t0 = Clock::now();
  while (since(t0) < kTimeoutSeconds) {
    if (csv_rows(file) >= rows) return true;
    if (!c.running()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

std::string vtu_name(long step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "particles_%06ld.vtu", step);
  return buf;
}

long last_diagnostics_step(const fs::path& out) {
  const auto d = io::read_csv(out / "diagnostics.csv");
  const int c = d.column("step");
  if (c < 0 || d.rows.empty()) return -1;
  return static_cast<long>(d.rows.back()[c]);
}

// Runs the long cavity into `out`, sends `sig` once diagnostics.csv has rows, and checks the
// clean stop; returns the step of the checkpoint (-1 on failure).
long interrupt_run(int sig, const char* name, const fs::path& out) {
  const fs::path case_file = source_dir() / "cases" / "cavity-re100.toml";
  std::vector<std::string> args{"run", case_file.string(), "--out", out.string()};
  for (const auto& a : long_cavity_args()) args.push_back(a);
  Child c(args, out.string() + "-scratch");
  if (!c.started()) return -1;
  if (!wait_for_rows(c, out / "diagnostics.csv", 20)) {
    ADD_FAILURE() << "no diagnostics rows within " << kTimeoutSeconds << " s; stderr:\n" << c.err();
    return -1;
  }
  c.signal(sig);
  if (!c.wait()) {
    ADD_FAILURE() << name << " did not end the run within " << kTimeoutSeconds << " s";
    return -1;
  }
  const std::string err = c.err();
  EXPECT_TRUE(c.exited()) << "killed by signal " << c.term_signal() << "; stderr:\n" << err;
  EXPECT_EQ(c.exit_status(), app::kInterrupted) << err;
  EXPECT_EQ(c.out(), "") << "--quiet prints no progress";

  EXPECT_TRUE(fs::exists(out / "checkpoint.h5"));
  const auto cp = io::read_checkpoint(out / "checkpoint.h5");
  EXPECT_GT(cp.step, 0);
  EXPECT_EQ(cp.step, last_diagnostics_step(out)) << "checkpoint and last diagnostics row";
  const auto s = read_summary(out);
  EXPECT_EQ(s.at("steps"), static_cast<double>(cp.step));
  EXPECT_EQ(s.at("simulated_time"), cp.time);
  EXPECT_EQ(s.at("exit_status"), app::kInterrupted);
  EXPECT_EQ(s.at("stop_signal"), sig);
  EXPECT_LT(cp.time, 1000);
  // The .vtu of the last step is in the series.
  EXPECT_TRUE(fs::exists(out / vtu_name(cp.step)));
  EXPECT_NE(slurp(out / "particles.pvd").find(vtu_name(cp.step)), std::string::npos);

  char time[64];
  std::snprintf(time, sizeof time, "%.6g", cp.time);
  const std::string checkpoint = (out / "checkpoint.h5").string();
  EXPECT_EQ(err, "sph: interrupted by " + std::string(name) + " at step " +
                     std::to_string(cp.step) + ", t = " + time + "; checkpoint written to " +
                     checkpoint + " (continue with: sph run " + case_file.string() + " --out " +
                     out.string() + " --set particles.spacing=0.05 --set time.end=1000 --restart " +
                     checkpoint + ")\n");
  return cp.step;
}

TEST(Interrupt, SigtermEndsTheRunWithACheckpointThatRestarts) {
  const auto out = fresh_dir("interrupt-sigterm");
  const long step = interrupt_run(SIGTERM, "SIGTERM", out);
  ASSERT_GT(step, 0);
  // Continue for 5 steps from the checkpoint, as the message says (plus time.max_steps).
  std::vector<std::string> args{"run", (source_dir() / "cases" / "cavity-re100.toml").string(),
                                "--out", out.string()};
  for (const auto& a : long_cavity_args()) args.push_back(a);
  for (const auto& a : {std::string("--set"), "time.max_steps=" + std::to_string(step + 5),
                        std::string("--restart"), (out / "checkpoint.h5").string()})
    args.push_back(a);
  Child c(args, out.string() + "-scratch-restart");
  ASSERT_TRUE(c.started());
  ASSERT_TRUE(c.wait()) << "the restart did not end within " << kTimeoutSeconds << " s";
  EXPECT_EQ(c.exit_status(), 0) << c.err();
  EXPECT_EQ(io::read_checkpoint(out / "checkpoint.h5").step, step + 5);
  EXPECT_EQ(last_diagnostics_step(out), step + 5);
  EXPECT_EQ(read_summary(out).count("exit_status"), 0u);
}

TEST(Interrupt, SigintEndsTheRunWithACheckpoint) {
  EXPECT_GT(interrupt_run(SIGINT, "SIGINT", fresh_dir("interrupt-sigint")), 0);
}

void sentinel_handler(int) {}

bool handler_is(int sig, void (*h)(int)) {
  struct sigaction cur {};
  sigaction(sig, nullptr, &cur);
  return cur.sa_handler == h;
}

// Installs sentinel_handler for SIGINT and SIGTERM for the lifetime of the object, then puts
// back what was there.
struct SentinelHandlers {
  struct sigaction old_int {
  }, old_term{};
  SentinelHandlers() {
    struct sigaction sa {};
    sa.sa_handler = sentinel_handler;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~SentinelHandlers() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

TEST(Interrupt, ACaughtSignalLeavesTheDefaultActionForTheNextOne) {
  const SentinelHandlers sentinel;
  {
    const app::InterruptHandlers handlers;
    EXPECT_EQ(app::interrupt_signal(), 0);
    EXPECT_FALSE(handler_is(SIGINT, sentinel_handler));
    ASSERT_EQ(::raise(SIGTERM), 0);  // caught: sets the flag only
    EXPECT_EQ(app::interrupt_signal(), SIGTERM);
    EXPECT_TRUE(handler_is(SIGINT, SIG_DFL));  // a second signal would end the process
    EXPECT_TRUE(handler_is(SIGTERM, SIG_DFL));
  }
  EXPECT_EQ(app::interrupt_signal(), 0);  // cleared with the handlers
  EXPECT_TRUE(handler_is(SIGINT, sentinel_handler));
  EXPECT_TRUE(handler_is(SIGTERM, sentinel_handler));
}

TEST(Interrupt, RequestInterruptStopsAnInProcessRunAndRunRestoresTheHandlers) {
  const SentinelHandlers sentinel;
  const auto out = fresh_dir("interrupt-request");
  // The run in a thread (time.max_steps bounds it should the request be missed), the request
  // from here once it has taken some steps.
  auto run = std::async(std::launch::async, [&] {
    return run_case("cavity-re100.toml", out,
                    {"particles.spacing=0.05", "time.end=1000", "time.max_steps=40000"});
  });
  const auto t0 = Clock::now();
  while (csv_rows(out / "diagnostics.csv") < 20 && since(t0) < kTimeoutSeconds &&
         run.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
  }
  app::request_interrupt();
  ASSERT_EQ(run.wait_for(std::chrono::seconds(static_cast<long>(kTimeoutSeconds))),
            std::future_status::ready)
      << "the run did not stop";
  EXPECT_EQ(run.get(), app::kInterrupted);
  const auto cp = io::read_checkpoint(out / "checkpoint.h5");
  EXPECT_GE(cp.step, 19);
  EXPECT_LT(cp.step, 40000);
  EXPECT_EQ(cp.step, last_diagnostics_step(out));
  EXPECT_EQ(read_summary(out).at("stop_signal"), app::kInterruptRequest);
  EXPECT_EQ(app::interrupt_signal(), 0);
  EXPECT_TRUE(handler_is(SIGINT, sentinel_handler));
  EXPECT_TRUE(handler_is(SIGTERM, sentinel_handler));
}

}  // namespace
}  // namespace sph::testing
