// gmnf: guided mesh normal filtering for 3D scans.
#include <algorithm>
#include <cstdio>
#include <exception>

#include "command.hpp"
#include "gmnf/core/error.hpp"
#include "gmnf/io/atomic_file.hpp"

namespace gmnf::cli {
std::vector<Command>& commands() {
  static std::vector<Command> list;
  return list;
}
}  // namespace gmnf::cli

int main(int argc, char** argv) {
  using namespace gmnf::cli;
  gmnf::install_interrupt_cleanup();
  CLI::App app{"gmnf " GMNF_VERSION " - guided mesh normal filtering (Zhang et al., PG 2015) for 3D scans"};
  app.set_version_flag("--version", "gmnf " GMNF_VERSION);
  app.require_subcommand(1);
  auto& list = commands();
  std::sort(list.begin(), list.end(), [](const Command& a, const Command& b) { return a.order < b.order; });
  for (const Command& command : list) command.add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kUsageError;
  } catch (const ExitRequest& request) {
    return request.code;
  } catch (const gmnf::Error& e) {
    std::fprintf(stderr, "gmnf: error: %s\n", e.what());
    return kRuntimeError;
  } catch (const std::exception& e) {
    // Nothing allocated here: the exception may be std::bad_alloc.
    std::fprintf(stderr, "gmnf: error: %s%s%s\n", argc > 1 ? argv[1] : "", argc > 1 ? ": " : "",
                 gmnf::exception_reason(e));
    return kRuntimeError;
  }
  return kSuccess;
}
