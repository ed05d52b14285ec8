// The `gimbal` command-line tool: gimbal's batch kernels for files and pipes.
//   gimbal matrix --seq SEQ [...]   angle triples to rotation matrices
//   gimbal info                     CPU features, compiled targets, the active one
// Exit status: 0 success, 2 bad usage or input (exit_usage_error), 1 internal error.
#include <cstdio>
#include <exception>
#include <new>
#include <span>
#include <string>
#include <string_view>

#include "cli.hpp"
#include "gimbal/version.hpp"

namespace gimbal::cli {

namespace {

constexpr const command* commands[] = {&matrix_command, &info_command};

std::string general_help() {
  std::string text =
      "usage: gimbal COMMAND [OPTIONS]\n"
      "\n"
      "Euler angles to rotation matrices with gimbal's SIMD batch kernels.\n"
      "\n"
      "commands:\n";
  for (const command* cmd : commands) {
    std::string line = "  " + std::string(cmd->name);
    line.resize(18, ' ');
    text += line + std::string(cmd->summary) + "\n";
  }
  text +=
      "  help [COMMAND]  Show this help, or a command's options.\n"
      "\n"
      "options:\n"
      "  -h, --help      show this help and exit\n"
      "  --version       print the version and exit\n"
      "\n"
      "Exit status: 0 success, 2 bad usage or input, 1 internal error.\n";
  return text;
}

const command* find_command(std::string_view name) {
  for (const command* cmd : commands)
    if (cmd->name == name) return cmd;
  return nullptr;
}

[[noreturn]] void unknown_command(std::string_view name) {
  std::string known;
  for (const command* cmd : commands) known += (known.empty() ? "" : ", ") + std::string(cmd->name);
  throw user_error("gimbal: unknown command " + std::string(name.starts_with('-') ? "or option '" : "'") +
                   std::string(name) + "' (commands: " + known + ", help; see 'gimbal --help')");
}

int print(const std::string& text) {
  if (std::fputs(text.c_str(), stdout) == EOF || std::fflush(stdout) != 0)
    throw user_error("gimbal: cannot write to <stdout>");
  return exit_ok;
}

int run(std::span<char* const> args) {
  if (args.empty()) throw user_error("gimbal: no command given (commands: matrix, info, help; see 'gimbal --help')");
  const std::string_view first = args[0];
  if (first == "--version") {
    if (args.size() > 1) throw user_error("gimbal: --version takes no arguments");
    return print("gimbal " GIMBAL_VERSION_STRING "\n");
  }
  if (first == "help" || first == "--help" || first == "-h") {
    if (args.size() == 1) return print(general_help());
    if (args.size() > 2) throw user_error("gimbal: help takes at most one command name");
    const command* cmd = find_command(args[1]);
    if (cmd == nullptr) unknown_command(args[1]);
    return print(help_text(*cmd));
  }
  const command* cmd = find_command(first);
  if (cmd == nullptr) unknown_command(first);
  const parsed_options options = parse_options(cmd->name, cmd->options, args.subspan(1));
  if (options.has("--help")) return print(help_text(*cmd));
  return cmd->run(options);
}

}  // namespace

}  // namespace gimbal::cli

int main(int argc, char** argv) {
  using namespace gimbal::cli;
  try {
    return run(std::span<char* const>(argv + 1, argc > 1 ? static_cast<std::size_t>(argc - 1) : 0));
  } catch (const user_error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return exit_usage_error;
  } catch (const std::bad_alloc&) {
    std::fputs("gimbal: out of memory\n", stderr);
    return exit_internal_error;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gimbal: internal error: %s\n", e.what());
    return exit_internal_error;
  } catch (...) {
    std::fputs("gimbal: internal error (unknown exception)\n", stderr);
    return exit_internal_error;
  }
}
