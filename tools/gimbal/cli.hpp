// Internals of the `gimbal` command-line tool: exit codes, the error that means "the user's fault",
// the option parser and the command table. Not part of the library's public surface.
#pragma once

#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gimbal::cli {

// Exit codes, the tool's contract with scripts.
inline constexpr int exit_ok = 0;
inline constexpr int exit_internal_error = 1;  // a bug or resource exhaustion: not the input's fault
inline constexpr int exit_usage_error = 2;     // bad command line, bad input, unreadable/unwritable file

// A problem with what the user gave us (arguments, input text, files). main() prints what() as is,
// on one or more lines, and exits with exit_usage_error.
struct user_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One option of a command. An empty `value_name` makes it a flag; otherwise it takes a value, given
// as "--name VALUE", "--name=VALUE" or (for the short alias) "-n VALUE".
struct option_spec {
  std::string_view name;        // "--seq"
  std::string_view alias;       // "-i", or empty
  std::string_view value_name;  // "SEQ", or empty for a flag
  std::string_view help;        // one line for `gimbal help COMMAND`
};

// The options found on a command line, by their long name. Each option appears at most once.
class parsed_options {
 public:
  bool has(std::string_view name) const { return values_.contains(name); }
  // The value of an option that takes one, or nullptr when it was not given.
  const std::string* value(std::string_view name) const {
    const auto it = values_.find(name);
    return it == values_.end() ? nullptr : &it->second;
  }
  void set(std::string_view name, std::string value) { values_.emplace(name, std::move(value)); }

 private:
  std::map<std::string_view, std::string, std::less<>> values_;
};

// Reads `args` (what follows the command name) against `specs`. Throws user_error for an unknown
// option (suggesting the nearest known one), a missing value, a value given to a flag, an option given
// twice, or any positional argument.
parsed_options parse_options(std::string_view command, std::span<const option_spec> specs,
                             std::span<char* const> args);

// A subcommand: `gimbal NAME [OPTIONS]`.
struct command {
  std::string_view name;
  std::string_view summary;                // one line for `gimbal --help`
  std::string_view usage;                  // "gimbal matrix --seq SEQ [...]"
  std::span<const option_spec> options;    // --help is added by the parser
  std::string_view details;                // paragraphs after the option list
  int (*run)(const parsed_options&);       // returns an exit code; throws user_error
};

extern const command matrix_command;
extern const command info_command;

// The help page of one command, as `gimbal help NAME` prints it.
std::string help_text(const command& cmd);

}  // namespace gimbal::cli
