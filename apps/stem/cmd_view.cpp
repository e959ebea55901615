// `stem view`: the browser episode viewer (docs/viewer.md).
//   stem view out/run                    one recorded episode (stem run --record --out out/run)
//   stem view out/stem out/fuel --port 8080   two episodes side by side on one clock
// Serves on 127.0.0.1 only and prints the URL; stop it with Ctrl-C.

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.h"
#include "stem/core/error.h"
#include "stem/core/paths.h"
#include "view_server.h"

namespace stem::app {
namespace {

/// The built page: <prefix>/share/stem/web next to an installed `stem`, else the build tree's.
std::string defaultWebDir() {
  namespace fs = std::filesystem;
  const std::string exe = executablePath();
  std::error_code ec;
  if (!exe.empty()) {
    const fs::path installed = fs::path(exe).parent_path() / ".." / "share" / "stem" / "web";
    if (fs::is_regular_file(installed / "index.html", ec))
      return installed.lexically_normal().string();
  }
  return STEM_WEB_DIR;
}

struct ViewOptions {
  std::vector<std::string> dirs;
  int port = 8377;
  std::string web_dir = defaultWebDir();
};

int view(const ViewOptions& o) {
  if (o.dirs.size() > 2)
    fail("stem view: give one or two episode directories, not ", o.dirs.size());
  ViewServer server(o.dirs, o.web_dir);
  const int port = server.bind(o.port);
  std::cout << "stem view: " << o.dirs.size() << " episode" << (o.dirs.size() > 1 ? "s" : "")
            << " at http://127.0.0.1:" << port << "/ (Ctrl-C to stop)" << std::endl;
  server.listen();
  return 0;
}

const CommandRegistration registration{Command{
    "view", "Serve the browser viewer of one or two recorded episodes on 127.0.0.1",
    [](CLI::App& sub) {
      auto o = std::make_shared<ViewOptions>();
      sub.add_option("dirs", o->dirs,
                     "Episode directories (stem run --record --out DIR), one or two")
          ->required();
      sub.add_option("--port", o->port, "TCP port on 127.0.0.1 (0 = any free port)")
          ->capture_default_str()
          ->check(CLI::Range(0, 65535));
      sub.add_option("--web-dir", o->web_dir, "Directory of the built page (index.html, viewer.js)")
          ->capture_default_str();
      return [o] { return view(*o); };
    }}};

}  // namespace
}  // namespace stem::app
