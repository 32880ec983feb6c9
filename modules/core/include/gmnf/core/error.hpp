#pragma once
/// The one error type of gmnf: what went wrong, in which file, at which element.
#include <exception>
#include <stdexcept>
#include <string>

namespace gmnf {

/// Thrown for bad input and failed operations. `what()` reads
/// "FILE: ELEMENT: REASON" (parts that are empty are left out), one line.
class Error : public std::runtime_error {
 public:
  explicit Error(std::string reason, std::string file = {}, std::string element = {});

  const std::string& reason() const { return reason_; }
  const std::string& file() const { return file_; }
  /// The element at fault, e.g. "line 12", "face 3", "vertex 7", "header".
  const std::string& element() const { return element_; }

 private:
  std::string reason_;
  std::string file_;
  std::string element_;
};

/// What an exception says, for a one-line error message: e.what(), except
/// for std::bad_alloc, whose what() ("std::bad_alloc") says nothing to a user
/// (a fixed text then: nothing is allocated while memory has run out).
const char* exception_reason(const std::exception& e);

/// A number as messages and reports print it: printf's %g (6 significant digits).
std::string number_text(double value);

}  // namespace gmnf
