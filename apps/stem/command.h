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

/// The options of every command that loads a scene file, spelled the same everywhere (the older
/// spellings of `stem run` stay as aliases): --search-path (--model-path), --label-map (--labels),
/// --strict.
inline void addSceneFileOptions(CLI::App& app, std::vector<std::string>& search_path,
                                std::string& label_map, bool& strict) {
  app.add_option("--search-path,--model-path", search_path,
                 "Directories for meshes, model:// URIs and includes of scene files (repeatable)");
  app.add_option("--label-map,--labels", label_map,
                 "SDF label mapping YAML (docs/scenes.md); a YAML scene's own label_map wins");
  app.add_flag("--strict", strict, "Missing meshes are errors instead of warnings");
}

struct CommandRegistration {
  explicit CommandRegistration(Command command) { commandRegistry().push_back(std::move(command)); }
};

}  // namespace stem::app
