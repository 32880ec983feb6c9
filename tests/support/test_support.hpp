#pragma once
// Helpers for the tests: temporary folders, the shared reference data, the gmnf binary.
#include <filesystem>
#include <string>

namespace gmnf::test {

constexpr int kSkipExitCode = 77;

/// A fresh empty folder, removed with its contents when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// ../shared/data beside the source tree, or an empty path when it is absent.
std::filesystem::path shared_data();

/// Marks the running test case as skipped (ctest shows "Skipped") with a reason on stderr.
void request_skip(const std::string& reason);
bool skip_requested();

/// Path of the built gmnf executable.
std::string gmnf_binary();

/// Runs a shell command, capturing stdout and stderr together; returns the exit status.
int run_command(const std::string& command, std::string* output = nullptr);

/// While it lives, the filters use the thread counts they are given
/// (GMNF_ADAPTIVE_THREADS=0): on a loaded machine the adaptive count would
/// give a run asked for 2 threads 1, and a comparison of the two would
/// compare nothing.
struct FixedThreads {
  FixedThreads();
  ~FixedThreads();
  FixedThreads(const FixedThreads&) = delete;
  FixedThreads& operator=(const FixedThreads&) = delete;
};

}  // namespace gmnf::test

/// Use at the top of a test case tagged [shared]: returns from it when the data is absent.
#define GMNF_REQUIRE_SHARED_DATA()                                                             \
  do {                                                                                         \
    if (gmnf::test::shared_data().empty()) {                                                   \
      gmnf::test::request_skip("../shared/data not found next to the source tree; skipped"); \
      return;                                                                                  \
    }                                                                                          \
  } while (0)
