// Finds and loads libgmnf_pcl_plugin.so on first use (see pcl_plugin.hpp).
#include "gmnf/core/pcl_plugin.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "gmnf/core/error.hpp"

namespace gmnf::pcl_plugin {
namespace {

constexpr const char* kFileName = "libgmnf_pcl_plugin.so";

// The folder of the executable or shared object that holds this code (the
// gmnf executable, a test, the Python module).
std::filesystem::path own_folder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&own_folder), &info) == 0 || info.dli_fname == nullptr) return {};
  std::error_code ec;
  const std::filesystem::path file = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? std::filesystem::path() : file.parent_path();
}

std::vector<std::string> candidates() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("GMNF_PCL_PLUGIN"); env && *env) paths.emplace_back(env);
#ifdef GMNF_PCL_PLUGIN_BUILD_PATH
  paths.emplace_back(GMNF_PCL_PLUGIN_BUILD_PATH);
#endif
  const std::filesystem::path here = own_folder();
  if (!here.empty()) {
    // bin/gmnf -> lib/gmnf; lib/python3/dist-packages/gmnf*.so -> lib/gmnf; lib/x86_64-linux-gnu/...
    for (const char* relative :
         {"../" GMNF_INSTALL_LIBDIR "/gmnf", "../lib/gmnf", "../../gmnf", "../../../" GMNF_INSTALL_LIBDIR "/gmnf", "."})
      paths.push_back((here / relative / kFileName).lexically_normal().string());
  }
  paths.emplace_back(std::string(GMNF_INSTALL_FULL_LIBDIR) + "/gmnf/" + kFileName);
  paths.emplace_back(kFileName);  // LD_LIBRARY_PATH and the loader's defaults
  return paths;
}

const Functions* load(std::string& tried) {
  for (const std::string& path : candidates()) {
    const bool bare = path.find('/') == std::string::npos;
    if (!bare && !std::filesystem::exists(path)) {
      tried += "; " + path + " (no such file)";
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* why = dlerror();
      tried += "; " + path + " (" + (why ? why : "cannot load") + ")";
      continue;
    }
    using Entry = const Functions* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, kEntryPoint));
    const Functions* functions = entry ? entry() : nullptr;
    if (!functions || functions->version != kVersion) {
      tried += "; " + path + " (not a gmnf PCL plugin of version " + std::to_string(kVersion) + ")";
      dlclose(handle);
      continue;
    }
    return functions;  // never unloaded: PCL's static objects live until exit
  }
  return nullptr;
}

}  // namespace

const Functions& functions() {
  static std::once_flag once;
  static const Functions* loaded = nullptr;
  static std::string tried;
  std::call_once(once, [] { loaded = load(tried); });
  if (!loaded)
    throw Error("cannot load gmnf's PCL plugin (" + std::string(kFileName) +
                ", needed for point clouds: PCD files, normals, greedy projection); tried" + tried.substr(1) +
                " (set GMNF_PCL_PLUGIN to its path)");
  return *loaded;
}

}  // namespace gmnf::pcl_plugin
