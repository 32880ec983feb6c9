#pragma once
/// Thread counts on shared machines (issue 17). OpenMP's barriers wait for
/// every thread of the team: when another process holds one of the cores, a
/// descheduled thread stalls each barrier for a scheduler time slice, and the
/// vertex update has one per sweep (200 at the defaults). A team no larger
/// than the cores that are free avoids that; the results do not depend on the
/// thread count (every sum runs in an order fixed by the mesh).
namespace gmnf {

/// The thread count to use for `requested` threads (0: all cores, as OpenMP's
/// default): at most `requested`, at most the cores this process may run on
/// minus those that other processes' runnable threads hold (from
/// /proc/loadavg, less this process's own runnable threads counted just
/// before and just after it; the least of up to `readings` readings 0.5 ms
/// apart, stopping at the first that shows no other runnable thread), and at
/// least 1. GMNF_ADAPTIVE_THREADS=0 in the environment turns the adaptation
/// off (then `requested`, or OpenMP's default for 0). A reading takes about
/// 0.1 ms.
int threads_for_free_cores(int requested, int readings = 3);

/// The thread count between iterations, from threads_for_free_cores(n, 1)
/// each: a reading sees whatever was runnable at that instant (the terminal
/// or pipe woken by a progress line, a kernel thread), and on an idle machine
/// such readings took most iterations of a run down to 1 thread. So the count
/// falls only when the readings of two consecutive iterations both see the
/// load; it rises at once when one sees free cores.
class FreeCoreFollower {
 public:
  /// `start`: the count in use (from the three readings at the start).
  explicit FreeCoreFollower(int start) : previous_(start) {}
  /// The count to use now, given this iteration's reading.
  int next(int reading) {
    const int count = reading > previous_ ? reading : previous_;
    previous_ = reading;
    return count;
  }

 private:
  int previous_;
};

}  // namespace gmnf
