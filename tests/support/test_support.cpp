#include "test_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>

namespace gmnf::test {
namespace {
bool skip_flag = false;
}

TempDir::TempDir() {
  std::random_device device;
  path_ = std::filesystem::temp_directory_path() /
          ("gmnf-test-" + std::to_string(::getpid()) + "-" + std::to_string(device()));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path shared_data() {
  const std::filesystem::path dir = GMNF_SHARED_DATA_DIR;
  std::error_code ec;
  if (std::filesystem::is_directory(dir / "meshes", ec)) return std::filesystem::weakly_canonical(dir);
  return {};
}

void request_skip(const std::string& reason) {
  std::cerr << "SKIPPED: " << reason << "\n";
  skip_flag = true;
}

bool skip_requested() { return skip_flag; }

std::string gmnf_binary() {
  if (const char* env = std::getenv("GMNF_BIN")) return env;
  return std::string(GMNF_BINARY_DIR) + "/bin/gmnf";
}

int run_command(const std::string& command, std::string* output) {
  const std::string full = command + " 2>&1";
  FILE* pipe = ::popen(full.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buffer{};
  std::string text;
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) text.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

FixedThreads::FixedThreads() { ::setenv("GMNF_ADAPTIVE_THREADS", "0", 1); }
FixedThreads::~FixedThreads() { ::unsetenv("GMNF_ADAPTIVE_THREADS"); }

}  // namespace gmnf::test
