#include "gmnf/core/error.hpp"

#include <cstdio>
#include <new>

namespace gmnf {
namespace {
std::string compose(const std::string& reason, const std::string& file, const std::string& element) {
  std::string message;
  if (!file.empty()) message += file + ": ";
  if (!element.empty()) message += element + ": ";
  message += reason;
  return message;
}
}  // namespace

Error::Error(std::string reason, std::string file, std::string element)
    : std::runtime_error(compose(reason, file, element)),
      reason_(std::move(reason)),
      file_(std::move(file)),
      element_(std::move(element)) {}

const char* exception_reason(const std::exception& e) {
  if (dynamic_cast<const std::bad_array_new_length*>(&e)) return e.what();  // a size bug, not a lack of memory
  if (dynamic_cast<const std::bad_alloc*>(&e))
    return "out of memory: the input needs more memory than this machine, or the process's limit (ulimit -v), "
           "can give";
  return e.what();
}

std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace gmnf
