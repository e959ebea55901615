#include "view_server.h"

#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "stem/core/error.h"

namespace stem::app {

namespace fs = std::filesystem;

ServeCheck resolveUnder(const fs::path& root, const std::string& relative, fs::path& resolved) {
  if (relative.empty()) return ServeCheck::kNotFound;
  if (relative.front() == '/' || relative.find('\\') != std::string::npos ||
      relative.find('\0') != std::string::npos)
    return ServeCheck::kForbidden;
  std::size_t begin = 0;
  while (begin <= relative.size()) {
    const std::size_t end = std::min(relative.find('/', begin), relative.size());
    const std::string segment = relative.substr(begin, end - begin);
    if (segment.empty() || segment == "." || segment == "..") return ServeCheck::kForbidden;
    begin = end + 1;
  }
  std::error_code ec;
  const fs::path target = fs::canonical(root / relative, ec);
  if (ec) return ServeCheck::kNotFound;
  // Component-wise prefix test: the resolved file (symlinks followed) must stay under root.
  auto r = root.begin();
  auto t = target.begin();
  for (; r != root.end(); ++r, ++t) {
    if (t == target.end() || *r != *t) return ServeCheck::kForbidden;
  }
  if (!fs::is_regular_file(target, ec)) return ServeCheck::kNotFound;
  resolved = target;
  return ServeCheck::kOk;
}

fs::path recordDirectoryOf(const std::string& dir) {
  std::error_code ec;
  for (const fs::path& candidate : {fs::path(dir), fs::path(dir) / "record"}) {
    if (fs::is_regular_file(candidate / "record.json", ec)) return fs::canonical(candidate);
  }
  fail(dir, ": no episode record (record.json or record/record.json); write one with `stem run ",
       "--record --out ", dir, "`");
}

namespace {

std::string contentType(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".json") return "application/json";
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".csv") return "text/csv";
  return "application/octet-stream";
}

bool readFile(const fs::path& file, std::string& out) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

/// Sends `body` through a content provider of known length: httplib compresses `set_content`
/// bodies of text types on every request when the client accepts it, and Debian's build enables
/// Brotli, which took about 1 s for the 0.6 MB viewer.js on this machine (docs/viewer.md). A
/// provider with a length is sent as it is.
void sendBytes(std::string bytes, const std::string& content_type, httplib::Response& res) {
  auto body = std::make_shared<const std::string>(std::move(bytes));
  res.set_content_provider(
      body->size(), content_type,
      [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        constexpr std::size_t kChunk = std::size_t{1} << 16;
        if (offset >= body->size()) return false;
        return sink.write(body->data() + offset, std::min({length, kChunk, body->size() - offset}));
      });
}

void sendFile(const fs::path& file, httplib::Response& res) {
  std::string body;
  if (!readFile(file, body)) {
    res.status = 404;
    return;
  }
  sendBytes(std::move(body), contentType(file), res);
}

}  // namespace

ViewServer::ViewServer(const std::vector<std::string>& record_dirs, const std::string& web_dir)
    : server_(std::make_unique<httplib::Server>()) {
  if (record_dirs.empty()) fail("stem view: give at least one episode directory");
  for (const auto& dir : record_dirs) {
    roots_.push_back(recordDirectoryOf(dir));
    names_.push_back(fs::path(dir).lexically_normal().filename().string().empty()
                         ? fs::path(dir).lexically_normal().parent_path().filename().string()
                         : fs::path(dir).lexically_normal().filename().string());
  }
  std::error_code ec;
  for (const char* asset : {"index.html", "viewer.js"}) {
    if (!fs::is_regular_file(fs::path(web_dir) / asset, ec)) {
      fail(web_dir, "/", asset,
           ": the viewer page is not built (run scripts/install-deps.sh for the npm packages, "
           "then rebuild), or pass --web-dir");
    }
  }
  web_dir_ = fs::canonical(web_dir);

  httplib::Server& s = *server_;
  // httplib's default sets SO_REUSEPORT, which would let a second server share the port; only
  // SO_REUSEADDR (quick restarts), so a port in use is an error.
  s.set_socket_options([](int sock) {  // POSIX: socket_t is int
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  s.set_default_headers({{"Cache-Control", "no-store"},
                         {"X-Content-Type-Options", "nosniff"},
                         {"Referrer-Policy", "no-referrer"}});
  // Read-only: every method but GET and HEAD is refused before routing.
  s.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (req.method == "GET" || req.method == "HEAD")
      return httplib::Server::HandlerResponse::Unhandled;
    res.status = 405;
    res.set_header("Allow", "GET, HEAD");
    return httplib::Server::HandlerResponse::Handled;
  });
  s.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    sendFile(web_dir_ / "index.html", res);
  });
  s.Get("/viewer.js", [this](const httplib::Request&, httplib::Response& res) {
    sendFile(web_dir_ / "viewer.js", res);
  });
  s.Get("/episodes.json", [this](const httplib::Request&, httplib::Response& res) {
    nlohmann::json episodes = nlohmann::json::array();
    for (std::size_t k = 0; k < roots_.size(); ++k) {
      episodes.push_back({{"index", k},
                          {"name", names_[k]},
                          {"record", "ep/" + std::to_string(k) + "/record.json"}});
    }
    sendBytes(nlohmann::json{{"episodes", episodes}}.dump(), "application/json", res);
  });
  s.Get(R"(/ep/(\d+)/(.*))", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string index = req.matches[1].str();
    if (index.size() > 3 || std::stoul(index) >= roots_.size()) {
      res.status = 404;
      return;
    }
    fs::path file;
    switch (resolveUnder(roots_[std::stoul(index)], req.matches[2].str(), file)) {
      case ServeCheck::kOk:
        sendFile(file, res);
        return;
      case ServeCheck::kForbidden:
        res.status = 403;
        return;
      case ServeCheck::kNotFound:
        res.status = 404;
        return;
    }
  });
  s.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    std::ostringstream body;
    body << res.status << "\n";
    res.set_content(body.str(), "text/plain");
  });
}

ViewServer::~ViewServer() = default;

int ViewServer::bind(int port) {
  if (port < 0 || port > 65535) fail("stem view: --port ", port, " must be in [0, 65535]");
  // Loopback only: the host is fixed, there is no option to change it.
  const int bound = port == 0 ? server_->bind_to_any_port("127.0.0.1")
                              : (server_->bind_to_port("127.0.0.1", port) ? port : -1);
  if (bound <= 0) fail("stem view: cannot listen on 127.0.0.1:", port, " (in use?)");
  return bound;
}

void ViewServer::listen() { server_->listen_after_bind(); }

void ViewServer::stop() { server_->stop(); }

}  // namespace stem::app
