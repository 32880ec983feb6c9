// Throughput of the mesh readers and writers (issue 17): reads each FILE,
// writes it as binary and ascii PLY, OBJ, binary STL and OFF into a temporary
// folder, reads each of those back, and prints the median MB/s of --repeat
// runs (MB = 10^6 bytes of the file; the page cache is warm after the first run).
//   gmnf_bench_io [--repeat R] [--only FORMAT] FILE...
// (--only ply-binary|ply-ascii|obj|stl-binary|off: that written format alone)
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "gmnf/io/mesh_io.hpp"

using namespace gmnf;
namespace fs = std::filesystem;

namespace {

template <typename F>
double median_seconds(int repeat, F&& run) {
  std::vector<double> times;
  for (int r = 0; r < repeat; ++r) {
    const auto start = std::chrono::steady_clock::now();
    run();
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5;
  std::string only;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (arg == "--only" && i + 1 < argc)
      only = argv[++i];
    else
      files.push_back(arg);
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: gmnf_bench_io [--repeat R] [--only FORMAT] FILE...\n");
    return 2;
  }
  const fs::path folder = fs::temp_directory_path() / ("gmnf_bench_io." + std::to_string(getpid()));
  fs::create_directories(folder);
  std::printf("| file | format | MB | read (s) | read MB/s | write (s) | write MB/s |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: |\n");
  try {
    for (const std::string& file : files) {
      const TriangleSoup soup = read_mesh_file(file).soup;
      const std::string stem =
          fs::path(file).parent_path().filename().string() + "/" + fs::path(file).filename().string();
      auto report = [&](const std::string& format, const fs::path& path, double write_seconds) {
        const double mb = static_cast<double>(fs::file_size(path)) / 1e6;
        const double read_seconds = median_seconds(repeat, [&] { (void)read_mesh_file(path); });
        if (write_seconds > 0)
          std::printf("| %s | %s | %.1f | %.4f | %.0f | %.4f | %.0f |\n", stem.c_str(), format.c_str(), mb,
                      read_seconds, mb / read_seconds, write_seconds, mb / write_seconds);
        else
          std::printf("| %s | %s (input) | %.1f | %.4f | %.0f | | |\n", stem.c_str(), format.c_str(), mb, read_seconds,
                      mb / read_seconds);
      };
      if (only.empty()) report(read_mesh_file(file).format, file, 0.0);
      struct Target {
        const char* format;
        const char* extension;
        bool binary;
      };
      for (const Target& t :
           {Target{"ply-binary", "ply", true}, Target{"ply-ascii", "ply", false}, Target{"obj", "obj", false},
            Target{"stl-binary", "stl", true}, Target{"off", "off", false}}) {
        if (!only.empty() && only != t.format) continue;
        const fs::path out = folder / (std::string("mesh_") + t.format + "." + t.extension);
        WriteOptions options;
        options.binary = t.binary;
        options.overwrite = true;
        const double write_seconds = median_seconds(repeat, [&] { write_mesh(soup, out, options); });
        report(t.format, out, write_seconds);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gmnf_bench_io: %s\n", e.what());
    fs::remove_all(folder);
    return 1;
  }
  fs::remove_all(folder);
  return 0;
}
