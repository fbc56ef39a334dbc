#pragma once
// One error type for bad files and bad parameters (STYLE.md 7): caught once in main and printed as
// `wearmap: error: <where>: <reason>`; exit 1 for runtime errors, 2 for usage errors.
#include <stdexcept>
#include <string>

namespace wearmap {

class Error : public std::runtime_error {
 public:
  // where: a file path (optionally with ":line" or " byte N"), a parameter name, or empty.
  Error(std::string where, std::string reason, int exit_code = 1)
      : std::runtime_error(where.empty() ? reason : where + ": " + reason),
        where_(std::move(where)), reason_(std::move(reason)), exit_code_(exit_code) {}
  const std::string& where() const { return where_; }
  const std::string& reason() const { return reason_; }
  int exit_code() const { return exit_code_; }

 private:
  std::string where_, reason_;
  int exit_code_;
};

// A usage error: exit code 2.
inline Error usage_error(std::string where, std::string reason) {
  return Error(std::move(where), std::move(reason), 2);
}

}  // namespace wearmap
