#include "gmnf/core/threads.hpp"

#include <omp.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

namespace gmnf {
namespace {

// Runnable threads of the whole machine (the "R" of /proc/loadavg's "R/T"), or -1.
int runnable_threads() {
  std::FILE* file = std::fopen("/proc/loadavg", "r");
  if (!file) return -1;
  double a, b, c;
  int running = -1, total = 0;
  if (std::fscanf(file, "%lf %lf %lf %d/%d", &a, &b, &c, &running, &total) != 5) running = -1;
  std::fclose(file);
  return running;
}

// Runnable threads of this process (state R in /proc/self/task/*/stat).
int own_runnable_threads() {
  int count = 0;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    std::FILE* file = std::fopen((task.path() / "stat").c_str(), "r");
    if (!file) continue;
    char line[512];
    const std::size_t n = std::fread(line, 1, sizeof line - 1, file);
    std::fclose(file);
    line[n] = '\0';
    const char* close = std::strrchr(line, ')');  // the state follows "(comm) "
    if (close && close[1] == ' ' && close[2] == 'R') ++count;
  }
  return std::max(count, 1);  // this thread runs
}

// Runnable threads of other processes, or -1 without /proc. The machine's
// count includes this process's own: an OpenMP worker still spinning after
// the last parallel region counts there, and goes to sleep a little later.
// Taken between two readings of this process's own runnable threads, the
// larger of which is subtracted, the estimate is right unless a worker fell
// asleep after the first of them and before the machine's count (then it is
// low by those workers; a thread woken meanwhile, which nothing here does,
// would make it high). Counting own threads only after the machine's count
// was wrong the other way, and often: on an idle machine, between
// iterations, readings showed a busy core in 6 of 12 iterations of a traced
// run, which the follower then confirmed. Of two such estimates in a row the
// larger is kept: with one worker (two cores), which falls asleep once, one
// of them is right. The kernel's counts are snapshots taken without a lock,
// so this is an estimate, not an exact count.
int other_runnable_threads() {
  int mine = own_runnable_threads();
  int theirs = 0;
  for (int half = 0; half < 2; ++half) {
    const int all = runnable_threads();
    if (all < 0) return -1;
    const int mine_after = own_runnable_threads();
    theirs = std::max(theirs, all - std::max(mine, mine_after));
    mine = mine_after;
  }
  return theirs;
}

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return static_cast<int>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
}

}  // namespace

int threads_for_free_cores(int requested, int readings) {
  const int wanted = requested > 0 ? requested : omp_get_max_threads();
  if (wanted <= 1) return wanted;
  if (const char* env = std::getenv("GMNF_ADAPTIVE_THREADS"); env && std::string(env) == "0") return requested;
  int others = -1;
  for (int sample = 0; sample < std::max(1, readings); ++sample) {
    if (sample > 0) std::this_thread::sleep_for(std::chrono::microseconds(500));
    const int theirs = other_runnable_threads();
    if (theirs < 0) return requested;  // no /proc: trust the caller
    others = others < 0 ? theirs : std::min(others, theirs);
    if (others == 0) break;  // no reading can show fewer
  }
  const int free_cores = std::max(1, usable_cores() - others);
  return std::min(wanted, free_cores);
}

}  // namespace gmnf
