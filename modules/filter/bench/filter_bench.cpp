// Benchmark and fidelity harness of the guided filter: reads noisy/original
// pairs, runs the filter at the given parameters, prints time per phase and the
// mean face-normal angle error against the original (face i against face i).
//   gmnf_bench_filter [--threads N] [--repeat R] [--normal-iterations K] [--fix-boundary]
//                     [--subdivide S] [--auto] NOISY.obj ORIGINAL.obj [NOISY ORIGINAL ...]
// --auto measures what choose_parameters and the whiteness test cost (bench_auto).
// --write-subdivided S OUT writes the first mesh (NOISY), Loop-subdivided S
// times, to OUT and exits (the 1.1 M-face input of scripts/bench --process).
// --subdivide S applies S steps of Loop subdivision (OpenMesh's tool) to both
// meshes first (a 4^S times larger mesh). Peak RSS is that of the filter call
// alone (VmHWM reset through /proc/self/clear_refs before it). "first run" is
// the first of the repeats: memory not yet touched by this process, as in a
// single `gmnf denoise` call; the median is over all repeats.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <fstream>

#include <sys/resource.h>

#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include "gmnf/core/geometry.hpp"
#include "gmnf/filter/auto_parameters.hpp"
#include "gmnf/filter/guided_filter.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/io/mesh_soup_io.hpp"

using namespace gmnf;

namespace {
double mean_angle_degrees(const TriangleSoup& a, const TriangleSoup& b) {
  const auto na = face_normals(a.positions, a.triangles);
  const auto nb = face_normals(b.positions, b.triangles);
  double sum = 0.0;
  for (std::size_t f = 0; f < na.size(); ++f)
    sum += std::acos(std::clamp(na[f].dot(nb[f]), -1.0, 1.0));
  return sum / static_cast<double>(na.size()) * 180.0 / M_PI;
}

TriangleSoup subdivided(const TriangleSoup& soup, int steps) {
  if (steps <= 0) return soup;
  Mesh mesh = make_mesh(soup);
  OpenMesh::Subdivider::Uniform::LoopT<Mesh, double> loop;
  loop.attach(mesh);
  loop(static_cast<std::size_t>(steps));
  loop.detach();
  mesh.garbage_collection();
  return to_soup(mesh);
}

/// Resets the peak resident set size, so that the next reading covers what follows only.
void reset_peak_rss() { std::ofstream("/proc/self/clear_refs") << "5"; }

/// Minor page faults of this process so far (each costs microseconds on a virtual machine).
long minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

/// Peak resident set size in MB (VmHWM).
double peak_rss_mb() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      double kb = 0;
      status >> kb;
      return kb / 1024.0;
    }
    std::getline(status, key);
  }
  return 0.0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
}  // namespace

// The model's name is its folder in the reference data (.../Bunny0.2/Noisy.obj); otherwise the file.
std::string model_name(const std::string& file, int subdivide) {
  const std::filesystem::path path(file);
  std::string name = path.has_parent_path() && path.parent_path().has_filename() ? path.parent_path().filename().string()
                                                                                  : path.filename().string();
  if (subdivide > 0) name += " Loop x" + std::to_string(subdivide);
  return name;
}

// --auto: what choosing costs, for each method of AutoRules (the
// recorrupted probes are filter runs of their own, inside "choose"). For
// each mesh: choose_parameters, the filter with the chosen parameters (with
// the whiteness method, the test each iteration), then the same parameters
// without the test for the iteration count that ran. The cost is the choice
// plus the test's own seconds (FilterReport::
// residual_test_seconds), also in units of the fixed run's time per
// iteration; "difference" is the choice plus the difference of the two runs,
// the same cost measured the other way (noisier: two runs' spread).
int bench_auto(const std::vector<std::string>& files, const GuidedFilterParams& base, int repeat, int subdivide) {
  std::printf("| mesh | method | faces | threads | iterations run | choose (s) | test (s) | auto filter (s) | fixed filter (s) | cost (s) | cost (iterations) | difference (iterations) | delta auto (deg) |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (std::size_t k = 0; k < files.size(); k += 2) {
    const TriangleSoup noisy = subdivided(read_mesh_file(files[k]).soup, subdivide);
    const TriangleSoup original = subdivided(read_mesh_file(files[k + 1]).soup, subdivide);
    for (const AutoMethod method : {AutoMethod::Recorrupted, AutoMethod::Whiteness}) {
      AutoRules rules;
      rules.method = method;
      std::vector<double> choose_s, test_s, auto_s, fixed_s;
      int run_iterations = 0;
      double delta = 0.0;
      for (int r = 0; r < repeat; ++r) {
        const auto start = std::chrono::steady_clock::now();
        const AutoParameters chosen = choose_parameters(noisy.positions, noisy.triangles, base, rules);
        choose_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        TriangleSoup work = noisy;
        const FilterReport a = guided_filter(work.positions, work.triangles, chosen.params);
        auto_s.push_back(a.total_seconds);
        test_s.push_back(a.residual_test_seconds);
        delta = mean_angle_degrees(work, original);
        run_iterations = a.normal_iterations_run;
        GuidedFilterParams fixed = chosen.params;
        fixed.stop_when_residual_white = false;
        fixed.normal_iterations = a.normal_iterations_run;
        TriangleSoup again = noisy;
        fixed_s.push_back(guided_filter(again.positions, again.triangles, fixed).total_seconds);
      }
      const double cost = median(choose_s) + median(test_s);
      const double difference = median(choose_s) + median(auto_s) - median(fixed_s);
      const double per_iteration = run_iterations > 0 ? median(fixed_s) / run_iterations : 0.0;
      const std::string name = model_name(files[k], subdivide);
      std::printf("| %s | %s | %zu | %d | %d | %.4f | %.4f | %.3f | %.3f | %.4f | %.2f | %.2f | %.3f |\n", name.c_str(),
                  to_string(method).c_str(), noisy.triangles.size(), base.threads > 0 ? base.threads : omp_get_max_threads(), run_iterations,
                  median(choose_s), median(test_s), median(auto_s), median(fixed_s), cost,
                  per_iteration > 0 ? cost / per_iteration : 0.0, per_iteration > 0 ? difference / per_iteration : 0.0,
                  delta);
      std::fflush(stdout);
    }
  }
  return 0;
}


// --limits: what the machine allows (issue 17). A STREAM-like triad
// a[i] = b[i] + s * c[i] on 3 x 32 MB arrays (24 bytes per element counted, as
// STREAM does) and a multiply-add loop of 16 independent chains (2 flops per
// step, vectorised as this build's flags allow), both on params.threads
// threads, best of 5. Then, per phase of one iteration, a model of the bytes
// it moves (each array it touches counted once per pass: the data are in
// locality order, so neighbours hit the cache) and of its flops per face, next
// to the measured time and the time the two limits allow (the larger of bytes
// / bandwidth and flops / flop rate).
double triad_gb_per_s(int threads) {
  const std::size_t n = 4u << 20;  // 4 Mi doubles = 32 MB per array
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
  double best = 0.0;
  for (int r = 0; r < 5; ++r) {
    const auto start = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static) num_threads(threads)
    for (long long i = 0; i < static_cast<long long>(n); ++i) a[static_cast<std::size_t>(i)] = b[static_cast<std::size_t>(i)] + 3.0 * c[static_cast<std::size_t>(i)];
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, 24.0 * n / seconds / 1e9);
  }
  if (a[n / 2] != 7.0) std::fprintf(stderr, "triad: wrong result\n");
  return best;
}

double gflops(int threads) {
  const long long steps = 20000000;
  double best = 0.0;
  for (int r = 0; r < 5; ++r) {
    double sink = 0.0;
    const auto start = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(threads) reduction(+ : sink)
    {
      double x[16];
      for (int k = 0; k < 16; ++k) x[k] = 1.0 + 1e-3 * k + omp_get_thread_num();
      const double m = 0.999999, add = 1e-7;
      for (long long i = 0; i < steps; ++i)
        for (int k = 0; k < 16; ++k) x[k] = x[k] * m + add;
      for (int k = 0; k < 16; ++k) sink += x[k];
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, 2.0 * 16 * steps * threads / seconds / 1e9);
    if (sink == 0.123) std::fprintf(stderr, "%f\n", sink);
  }
  return best;
}

int print_limits(const std::vector<std::string>& files, GuidedFilterParams params) {
  const int threads = params.threads > 0 ? params.threads : omp_get_max_threads();
  const double bandwidth = triad_gb_per_s(threads);
  const double flop_rate = gflops(threads);
  std::printf("probes, %d threads: triad %.1f GB/s, multiply-add %.1f Gflop/s\n\n", threads, bandwidth, flop_rate);
  std::printf("| mesh | phase | bytes/face | flops/face | measured (ms/iter) | limit (ms/iter) | measured / limit |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: |\n");
  for (std::size_t k = 0; k < files.size(); k += 2) {
    TriangleSoup work = read_mesh_file(files[k]).soup;
    const double faces = static_cast<double>(work.triangles.size());
    const double vertices_per_face = static_cast<double>(work.positions.size()) / faces;
    FilterReport report;
    std::vector<double> per_phase[4];
    for (int r = 0; r < 3; ++r) {
      TriangleSoup copy = work;
      report = guided_filter(copy.positions, copy.triangles, params);
      const IterationTiming t = report.sum();
      per_phase[0].push_back(t.normals);
      per_phase[1].push_back(t.guidance);
      per_phase[2].push_back(t.filtering);
      per_phase[3].push_back(t.vertex_update);
    }
    const double m = report.mean_neighborhood_size;
    const double ring = 13.0;  // faces sharing a vertex with a face (closed meshes: about 12 + itself)
    const double sweeps = params.vertex_iterations;
    struct Phase {
      const char* name;
      double bytes, flops;
    };
    const Phase phases[4] = {
        // positions (24 B per vertex), triangles 12, normals read + written 48, targets 24, areas 8, centroids 24;
        // cross product, norm, division, centroid, fold tests
        {"normals", 24 * vertices_per_face + 12 + 48 + 24 + 8 + 24, 45},
        // normals 24 + areas 8 read, the 16-byte member records written and read, face ring indices 4 per entry,
        // patch records (H and mean, 16 B) written and read, guidance written 24; per ring face: a normal sum and
        // the range/saliency terms (about 12 flops; the diameters' squared distances run in single precision)
        {"guidance", 24 + 8 + 2 * 16 + 4 * ring + 2 * 16 + 24, 12 * ring * 2},
        // kernel records written and read (48 B each, single precision), N_i indices 4 per entry, filtered written
        // 24, normals read 24; per neighbour: two squared distances (16), the exponent (3), exp (about 20), the
        // weighted sum (6)
        {"filtering", 48 * 2 + 4 * m + 24 + 24, 45 * m},
        // per sweep (single precision): triangles 12, normals 24, face terms written and read (2 x 16), vertex ->
        // face lists (3 x 4 B), per vertex its 48-byte sweep record and its move read and written (2 x 16); per
        // face 14 flops, per incidence 3, per vertex 24
        {"vertex update", sweeps * (12 + 24 + 2 * 16 + 12 + (48 + 32) * vertices_per_face),
         sweeps * (14 + 3 * 3 + 24 * vertices_per_face)},
    };
    const double iterations = std::max(1, report.normal_iterations_run);
    for (int p = 0; p < 4; ++p) {
      const double measured_ms = median(per_phase[p]) / iterations * 1e3;
      const double limit_ms =
          std::max(phases[p].bytes * faces / (bandwidth * 1e9), phases[p].flops * faces / (flop_rate * 1e9)) * 1e3;
      std::printf("| %s | %s | %.0f | %.0f | %.2f | %.2f | %.1fx |\n", model_name(files[k], 0).c_str(), phases[p].name,
                  phases[p].bytes, phases[p].flops, measured_ms, limit_ms, measured_ms / limit_ms);
    }
    std::printf("| %s | (mean neighbourhood %.1f faces, %d threads used) | | | | | |\n", model_name(files[k], 0).c_str(), m,
                report.threads);
  }
  return 0;
}

int main(int argc, char** argv) {
  GuidedFilterParams params;
  int repeat = 3;
  int subdivide = 0;
  bool choose = false, limits = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (arg == "--threads") params.threads = std::atoi(value().c_str());
    else if (arg == "--repeat") repeat = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--normal-iterations") params.normal_iterations = std::atoi(value().c_str());
    else if (arg == "--vertex-iterations") params.vertex_iterations = std::atoi(value().c_str());
    else if (arg == "--neighborhood") params.neighborhood = parse_neighborhood(value());
    else if (arg == "--guidance") params.guidance = parse_guidance(value());
    else if (arg == "--fix-boundary") params.fix_boundary = true;
    else if (arg == "--subdivide") subdivide = std::atoi(value().c_str());
    else if (arg == "--auto") choose = true;
    else if (arg == "--limits") limits = true;
    else if (arg == "--write-subdivided") {
      const int steps = std::atoi(value().c_str());
      const std::string out = value();
      if (i + 1 >= argc) {
        std::fprintf(stderr, "usage: gmnf_bench_filter --write-subdivided S OUT MESH\n");
        return 2;
      }
      WriteOptions options;
      options.overwrite = true;
      write_mesh(subdivided(read_mesh_file(argv[++i]).soup, steps), out, options);
      return 0;
    } else files.push_back(arg);
  }
  if (files.empty() || files.size() % 2 != 0) {
    std::fprintf(stderr, "usage: gmnf_bench_filter [options] [--auto] NOISY ORIGINAL [NOISY ORIGINAL ...]\n");
    return 2;
  }
  if (choose) return bench_auto(files, params, repeat, subdivide);
  if (limits) return print_limits(files, params);
  std::printf("| mesh | faces | threads | median total (s) | first run (s) | setup (s) | per iteration (ms) | normals (ms) | guidance (ms) | filtering (ms) | vertex update (ms) | Mfaces*iter/s | peak RSS (MB) | delta (deg) |\n");
  std::printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (std::size_t k = 0; k < files.size(); k += 2) {
    // GMNF_BENCH_AS_CLI=1: read as gmnf denoise does (read_mesh_soup: the clean-manifold check) and filter in place.
    const bool as_cli = std::getenv("GMNF_BENCH_AS_CLI") && std::string(std::getenv("GMNF_BENCH_AS_CLI")) == "1";
    TriangleSoup cli_soup;
    if (as_cli) cli_soup = read_mesh_soup(files[k]).soup;
    const TriangleSoup noisy = as_cli ? TriangleSoup() : subdivided(read_mesh_file(files[k]).soup, subdivide);
    const TriangleSoup original = subdivided(read_mesh_file(files[k + 1]).soup, subdivide);
    std::vector<long> faults;
    std::vector<double> total, setup, normals, guidance, filtering, update, order, adjacency, neighborhood, patch;
    double delta = 0.0, peak = 0.0;
    int threads_used = 0;
    std::size_t faces_n = 0;
    for (int r = 0; r < repeat; ++r) {
      TriangleSoup work = as_cli && r == 0 ? std::move(cli_soup) : as_cli ? read_mesh_soup(files[k]).soup : noisy;
      faces_n = work.triangles.size();
      reset_peak_rss();
      const long faults_before = minor_faults();
      const FilterReport report = guided_filter(work.positions, work.triangles, params);
      faults.push_back(minor_faults() - faults_before);
      threads_used = report.threads;
      peak = std::max(peak, peak_rss_mb());
      const IterationTiming t = report.sum();
      total.push_back(report.total_seconds);
      setup.push_back(report.setup_seconds);
      order.push_back(report.order_seconds);
      adjacency.push_back(report.adjacency_seconds);
      neighborhood.push_back(report.neighborhood_seconds);
      patch.push_back(report.patch_seconds);
      guidance.push_back(t.guidance);
      normals.push_back(t.normals);
      filtering.push_back(t.filtering);
      update.push_back(t.vertex_update);
      delta = mean_angle_degrees(work, original);
    }
    const int threads = threads_used;  // fewer than asked when other processes hold cores
    const double rate = faces_n * params.normal_iterations / median(total) / 1e6;
    // Per iteration: the median of each phase's sum over the iterations, divided by their number.
    const double per_iteration = params.normal_iterations > 0 ? 1e3 / params.normal_iterations : 0.0;
    const std::string name = model_name(files[k], subdivide);
    std::printf("| %s | %zu | %d | %.3f | %.3f | %.3f | %.1f | %.2f | %.2f | %.2f | %.2f | %.2f | %.0f | %.3f |\n", name.c_str(),
                faces_n, threads, median(total), total.front(), median(setup),
                (median(total) - median(setup)) * per_iteration, median(normals) * per_iteration,
                median(guidance) * per_iteration, median(filtering) * per_iteration, median(update) * per_iteration,
                rate, peak, delta);
    std::fflush(stdout);
    std::fprintf(stderr, "%s, %d threads: setup %.3f s = order %.3f + adjacency %.3f + neighbourhoods %.3f + patches %.3f; "
                 "page faults per call: %ld first, %ld last\n",
                 name.c_str(), threads, median(setup), median(order), median(adjacency), median(neighborhood),
                 median(patch), faults.front(), faults.back());
  }
  return 0;
}
