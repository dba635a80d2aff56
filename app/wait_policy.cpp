// OpenMP's waiting threads on a shared machine. libgomp's default lets a thread that waits at the
// end of a parallel region spin for a while, and beside another busy job the spinning threads take
// the cores from the threads that still have work. sph therefore runs with OMP_WAIT_POLICY=PASSIVE
// (waiting threads sleep) unless the user set OMP_WAIT_POLICY or GOMP_SPINCOUNT or asked for one
// thread (OMP_NUM_THREADS=1).
//
// libgomp reads both variables once, in its library constructor, before main(), and a setenv
// before that constructor does not last (libc's own initialisation puts back the environment the
// kernel passed). So the program is started again with the variable added: from the executable's
// .preinit_array, which runs after the libraries are loaded but before any of their constructors
// (VTK's, libgomp's), with execve of /proc/self/exe, the same argv and the environment plus
// OMP_WAIT_POLICY=PASSIVE. The process keeps its id. Loading the libraries again costs a few tens
// of milliseconds, so only the subcommands that compute (run, sweep, paper, render) do it. The
// re-executed program finds the variable set, which ends the chain; should execve fail, the run
// goes on with libgomp's default. This file must be linked into the executable itself (a static
// library's unreferenced object would be dropped).
#include <unistd.h>

#include <cstring>
#include <initializer_list>

namespace {

bool names(const char* entry, const char* name) {
  const std::size_t n = std::strlen(name);
  return std::strncmp(entry, name, n) == 0 && entry[n] == '=';
}

// Runs before malloc and the libraries are initialised: reads only its arguments and builds the new
// environment in a static array.
void use_passive_wait_policy(int argc, char** argv, char** envp) {
  if (argc < 2) return;
  bool computes = false;
  for (const char* c : {"run", "sweep", "paper", "render"})
    computes |= std::strcmp(argv[1], c) == 0;
  if (!computes) return;
  static char policy[] = "OMP_WAIT_POLICY=PASSIVE";
  static char* env[4096];
  std::size_t n = 0;
  for (char** e = envp; *e != nullptr; ++e) {
    if (names(*e, "OMP_WAIT_POLICY") || names(*e, "GOMP_SPINCOUNT") ||
        std::strcmp(*e, "OMP_NUM_THREADS=1") == 0)
      return;  // the user's choice stands (and the re-executed program stops here)
    if (n + 2 >= sizeof env / sizeof env[0]) return;
    env[n++] = *e;
  }
  env[n++] = policy;
  env[n] = nullptr;
  execve("/proc/self/exe", argv, env);
}

__attribute__((section(".preinit_array"),
               used)) void (*const kUsePassiveWaitPolicy)(int, char**,
                                                          char**) = &use_passive_wait_policy;

}  // namespace
