#pragma once
// The read-only HTTP server of `stem view` (cpp-httplib): the viewer page (index.html, viewer.js
// from the built web directory) and the files of up to a few episode record directories, bound to
// 127.0.0.1 only. Only GET and HEAD are answered; nothing is ever written.
//
// URL space:
//   /                     index.html of the web directory
//   /viewer.js            the bundled page script
//   /episodes.json        {"episodes": [{"index": k, "name": ..., "record": "ep/k/record.json"}]}
//   /ep/<k>/<relative>    a regular file under record directory k (see resolveUnder)
// Anything else is 404; a path that tries to leave its directory is 403.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace httplib {
class Server;
}

namespace stem::app {

enum class ServeCheck { kOk, kForbidden, kNotFound };

/// Resolves `relative` (a URL path below a served directory, already percent-decoded) under
/// `root` (canonical). Forbidden: empty segments, "." or "..", a leading '/', backslashes, NUL
/// bytes, or a canonical target (symlinks resolved) outside `root`. Not found: missing or not a
/// regular file. On kOk `resolved` is the canonical file path.
ServeCheck resolveUnder(const std::filesystem::path& root, const std::string& relative,
                        std::filesystem::path& resolved);

/// The record directory of `dir`: `dir` itself when it holds record.json, else dir/record (stem
/// run --record's layout). Throws stem::Error naming `dir` when neither holds record.json.
std::filesystem::path recordDirectoryOf(const std::string& dir);

class ViewServer {
 public:
  /// `record_dirs`: episode directories (see recordDirectoryOf); `web_dir`: the built page
  /// (index.html + viewer.js). Throws stem::Error for a missing record or page.
  ViewServer(const std::vector<std::string>& record_dirs, const std::string& web_dir);
  ~ViewServer();

  /// Binds 127.0.0.1:port (0 = any free port) and returns the port; throws stem::Error when the
  /// port cannot be bound.
  int bind(int port);
  /// Serves until stop() (blocking).
  void listen();
  void stop();

 private:
  std::vector<std::filesystem::path> roots_;
  std::vector<std::string> names_;
  std::filesystem::path web_dir_;
  std::unique_ptr<httplib::Server> server_;
};

}  // namespace stem::app
