// `stem`: command-line entry point. Subcommands register themselves (see command.h).

#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

#include "command.h"
#include "stem/core/error.h"
#include "stem/core/paths.h"

namespace stem::app {
std::vector<Command>& commandRegistry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace stem::app

int main(int argc, char** argv) {
  using stem::app::commandRegistry;
  CLI::App app{"stem: semantic target search and exploration for micro aerial vehicles"};
  app.set_version_flag("--version", [] {
    // The data directory (method presets, built-in scenes) this binary reads.
    std::string data;
    try {
      data = stem::dataDirectory();
    } catch (const stem::Error& e) {
      data = std::string("not found: ") + e.what();
    }
    return std::string("stem ") + STEM_VERSION + "\ndata directory: " + data;
  });
  app.require_subcommand(0, 1);
  app.footer("Run 'stem <command> --help' for the options of one command.");

  auto& commands = commandRegistry();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<std::string, std::function<int()>> actions;
  for (const auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    actions[command.name] = command.setup(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (const auto& [name, action] : actions) {
    if (!app.got_subcommand(name)) continue;
    try {
      return action();
    } catch (const stem::Error& e) {
      std::cerr << "stem " << name << ": error: " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "stem " << name << ": internal error: " << e.what() << "\n";
      return 3;
    }
  }
  std::cout << app.help();
  return 0;
}
