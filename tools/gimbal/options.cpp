// The tool's option parser: small on purpose, so that every mistake gets a message that names the
// option, the command and what was expected.
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "cli.hpp"
#include "text_io.hpp"

namespace gimbal::cli {

namespace {

constexpr option_spec help_option{"--help", "-h", "", "show this help and exit"};

// Levenshtein distance, for "did you mean" hints.
std::size_t edit_distance(std::string_view from, std::string_view to) {
  std::vector<std::size_t> row(to.size() + 1);
  for (std::size_t j = 0; j <= to.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= from.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= to.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (from[i - 1] == to[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[to.size()];
}

const option_spec* find(std::span<const option_spec> specs, std::string_view name) {
  if (name == help_option.name || name == help_option.alias) return &help_option;
  for (const option_spec& spec : specs)
    if (name == spec.name || (!spec.alias.empty() && name == spec.alias)) return &spec;
  return nullptr;
}

std::string suggestion(std::span<const option_spec> specs, std::string_view name) {
  const option_spec* best = nullptr;
  std::size_t best_distance = 3;  // farther than 2 edits is not a typo
  for (const option_spec& spec : specs) {
    const std::size_t d = edit_distance(name, spec.name);
    if (d < best_distance) best = &spec, best_distance = d;
  }
  return best ? "; did you mean '" + std::string(best->name) + "'?" : std::string();
}

}  // namespace

parsed_options parse_options(std::string_view command, std::span<const option_spec> specs,
                             std::span<char* const> args) {
  const std::string where = "gimbal " + std::string(command) + ": ";
  const std::string see_help = " (see 'gimbal help " + std::string(command) + "')";
  parsed_options found;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string_view arg = args[k];
    if (arg.size() < 2 || arg[0] != '-' || arg == "--")
      throw user_error(where + "unexpected argument " + quoted(arg) + see_help);
    std::string_view name = arg;
    std::optional<std::string_view> attached;  // the VALUE of "--name=VALUE"
    if (arg.starts_with("--"))
      if (const auto eq = arg.find('='); eq != std::string_view::npos) {
        name = arg.substr(0, eq);
        attached = arg.substr(eq + 1);
      }
    const option_spec* spec = find(specs, name);
    if (spec == nullptr)
      throw user_error(where + "unknown option " + quoted(name) + suggestion(specs, name) + see_help);
    if (found.has(spec->name)) throw user_error(where + "option " + std::string(spec->name) + " given twice");
    if (spec->value_name.empty()) {
      if (attached) throw user_error(where + "option " + std::string(spec->name) + " takes no value");
      found.set(spec->name, {});
      continue;
    }
    if (attached) {
      found.set(spec->name, std::string(*attached));
      continue;
    }
    // The value is the next argument; one that looks like a long option means the value was forgotten
    // ("-" alone is a value: standard input or output).
    if (k + 1 == args.size() || std::string_view(args[k + 1]).starts_with("--"))
      throw user_error(where + "option " + std::string(name) + " needs a value (" + std::string(name) + " " +
                       std::string(spec->value_name) + "; see 'gimbal help " + std::string(command) + "')");
    found.set(spec->name, args[++k]);
  }
  return found;
}

std::string help_text(const command& cmd) {
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string temporaries.
  std::string text = "usage: ";
  text.append(cmd.usage).append("\n\n").append(cmd.summary).append("\n\noptions:\n");
  auto add = [&text](const option_spec& spec) {
    std::string left = "  ";
    if (!spec.alias.empty()) left.append(spec.alias).append(", ");
    left.append(spec.name);
    if (!spec.value_name.empty()) left.append(" ").append(spec.value_name);
    left.resize(std::max<std::size_t>(left.size() + 2, 24), ' ');
    text.append(left).append(spec.help).append("\n");
  };
  for (const option_spec& spec : cmd.options) add(spec);
  add(help_option);
  if (!cmd.details.empty()) text.append("\n").append(cmd.details);
  return text;
}

}  // namespace gimbal::cli
