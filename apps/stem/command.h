#pragma once
// Subcommand registry of the `stem` command line. Each cmd_<name>.cpp defines one Command and
// registers it with a static StemCommandRegistration, so adding a subcommand touches one file.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace stem::app {

struct Command {
  std::string name;
  std::string description;
  /// Adds the subcommand's options to `sub` and returns the action run when it is selected.
  /// The action returns the process exit code.
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

/// All registered commands, sorted by name when listed.
std::vector<Command>& commandRegistry();

struct CommandRegistration {
  explicit CommandRegistration(Command command) { commandRegistry().push_back(std::move(command)); }
};

}  // namespace stem::app
