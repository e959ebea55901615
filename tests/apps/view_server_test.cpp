// `stem view`'s server (issue 19): only files under the given record directories are served
// (traversal, absolute paths and symlinks out refused), it is read-only and bound to loopback.

#include "view_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "stem/core/error.h"

namespace stem::app {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

/// A temporary tree: web/{index.html,viewer.js}, run/record/{record.json,iterations.bin,sub/a.txt},
/// secret.txt beside it and symlinks in the record directory pointing in and out.
struct Tree {
  fs::path root;
  Tree() {
    // One tree per test and process: ctest runs these tests in parallel processes.
    const testing::TestInfo* test = testing::UnitTest::GetInstance()->current_test_info();
    root = fs::path(testing::TempDir()) /
           ("stem_view_server_" + std::string(test ? test->name() : "none") + "_" +
            std::to_string(::getpid()));
    fs::remove_all(root);
    write(root / "web/index.html", "<html>viewer</html>");
    write(root / "web/viewer.js", "// js");
    write(root / "run/record/record.json", "{\"format\":\"stem-episode-record\"}");
    write(root / "run/record/iterations.bin", "STEMREC");
    write(root / "run/record/sub/a.txt", "inside");
    write(root / "run/secret.txt", "SECRET");
    write(root / "other/record.json", "{}");
    fs::create_symlink(root / "run/secret.txt", root / "run/record/link_out");
    fs::create_symlink(root / "run", root / "run/record/dir_out");
    fs::create_symlink(root / "run/record/sub/a.txt", root / "run/record/link_in");
  }
  ~Tree() {
    std::error_code ignored;
    fs::remove_all(root, ignored);
  }
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;
  fs::path record() const { return fs::canonical(root / "run/record"); }
};

TEST(ResolveUnder, AcceptsFilesInsideAndRefusesEverythingElse) {
  const Tree tree;
  const fs::path r = tree.record();
  fs::path out;
  EXPECT_EQ(resolveUnder(r, "record.json", out), ServeCheck::kOk);
  EXPECT_EQ(out, r / "record.json");
  EXPECT_EQ(resolveUnder(r, "sub/a.txt", out), ServeCheck::kOk);
  EXPECT_EQ(resolveUnder(r, "link_in", out), ServeCheck::kOk);  // a symlink that stays inside

  for (const char* bad :
       {"../secret.txt", "sub/../../secret.txt", "..", ".", "./record.json", "sub//a.txt",
        "/etc/passwd", "//etc/passwd", "sub\\a.txt", "link_out", "dir_out/secret.txt", "sub/"}) {
    EXPECT_EQ(resolveUnder(r, bad, out), ServeCheck::kForbidden) << bad;
  }
  EXPECT_EQ(resolveUnder(r, std::string("record.json\0x", 13), out), ServeCheck::kForbidden);
  EXPECT_EQ(resolveUnder(r, "missing.json", out), ServeCheck::kNotFound);
  EXPECT_EQ(resolveUnder(r, "sub", out), ServeCheck::kNotFound);  // a directory
  EXPECT_EQ(resolveUnder(r, "", out), ServeCheck::kNotFound);
}

TEST(RecordDirectory, FindsRecordOrNamesTheDirectory) {
  const Tree tree;
  EXPECT_EQ(recordDirectoryOf((tree.root / "run").string()), tree.record());
  EXPECT_EQ(recordDirectoryOf((tree.root / "run/record").string()), tree.record());
  try {
    recordDirectoryOf((tree.root / "web").string());
    FAIL() << "expected stem::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("web"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--record"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ViewServer({(tree.root / "run").string()}, (tree.root / "run").string()), Error);
}

/// Sends `request` verbatim (no client-side normalisation) and returns the status code.
int rawStatus(int port, const std::string& request, std::string* body = nullptr) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return -1;
  }
  (void)!::write(fd, request.data(), request.size());
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fd, buffer, sizeof(buffer))) > 0;) response.append(buffer, n);
  ::close(fd);
  if (body) *body = response;
  int status = -1;
  std::sscanf(response.c_str(), "HTTP/1.1 %d", &status);
  return status;
}

int get(int port, const std::string& target, std::string* body = nullptr) {
  return rawStatus(
      port, "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n", body);
}

/// A running server on a free loopback port, stopped and joined on destruction.
struct Running {
  ViewServer server;
  int port = 0;
  std::thread thread;
  Running(const Tree& tree)
      : server({(tree.root / "run").string(), (tree.root / "other").string()},
               (tree.root / "web").string()) {
    port = server.bind(0);
    thread = std::thread([this] { server.listen(); });
    // A response proves the accept loop runs (so stop() in the destructor cannot be missed).
    for (int i = 0; i < 100 && get(port, "/") != 200; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ~Running() {
    server.stop();
    thread.join();
  }
};

TEST(ViewServer, ServesThePageAndRecordsOnly) {
  const Tree tree;
  Running running(tree);
  const int port = running.port;
  std::string body;
  EXPECT_EQ(get(port, "/", &body), 200);
  EXPECT_NE(body.find("<html>viewer</html>"), std::string::npos);
  EXPECT_EQ(get(port, "/viewer.js"), 200);
  EXPECT_EQ(get(port, "/episodes.json", &body), 200);
  EXPECT_NE(body.find("\"ep/1/record.json\""), std::string::npos) << body;
  EXPECT_EQ(get(port, "/ep/0/record.json", &body), 200);
  EXPECT_NE(body.find("stem-episode-record"), std::string::npos);
  EXPECT_NE(body.find("application/json"), std::string::npos);
  EXPECT_EQ(get(port, "/ep/0/sub/a.txt"), 200);
  EXPECT_EQ(get(port, "/ep/1/record.json"), 200);
  EXPECT_EQ(get(port, "/ep/2/record.json"), 404);
  EXPECT_EQ(get(port, "/ep/0/missing"), 404);
  EXPECT_EQ(get(port, "/index.html/../../run/secret.txt") == 200, false);

  // Traversal in every spelling, absolute paths, symlinks out: never the secret.
  for (const char* bad :
       {"/ep/0/../secret.txt", "/ep/0/sub/../../secret.txt", "/ep/0/%2e%2e/secret.txt",
        "/ep/0/%2E%2E%2Fsecret.txt", "/ep/0/..%2fsecret.txt", "/ep/0//etc/passwd",
        "/ep/0/%2Fetc%2Fpasswd", "/ep/0/link_out", "/ep/0/dir_out/secret.txt",
        "/ep/0/..\\secret.txt", "/ep/0/%5c..%5csecret.txt", "/ep/0/record.json%00.png",
        "/../run/secret.txt", "/ep/1/../../run/secret.txt", "/etc/passwd"}) {
    const int status = get(port, bad, &body);
    EXPECT_TRUE(status == 403 || status == 404 || status == 400) << bad << " gave " << status;
    EXPECT_EQ(body.find("SECRET"), std::string::npos) << bad;
    EXPECT_EQ(body.find("root:"), std::string::npos) << bad;
  }
  EXPECT_EQ(get(port, "/ep/0/link_out"), 403);
  EXPECT_EQ(get(port, "/ep/0/%2e%2e/secret.txt"), 403);
}

TEST(ViewServer, SendsFilesUncompressedWithTheirLength) {
  // Debian's httplib compresses text bodies with Brotli when the client accepts it, which took
  // about 1 s for the viewer bundle; files go out as they are (docs/viewer.md).
  const Tree tree;
  Running running(tree);
  std::string response;
  const std::string accept =
      " HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept-Encoding: gzip, deflate, br\r\n"
      "Connection: close\r\n\r\n";
  for (const char* target : {"/viewer.js", "/", "/episodes.json", "/ep/0/record.json"}) {
    ASSERT_EQ(rawStatus(running.port, std::string("GET ") + target + accept, &response), 200)
        << target;
    EXPECT_EQ(response.find("Content-Encoding"), std::string::npos) << target << ":\n" << response;
    EXPECT_NE(response.find("Content-Length: "), std::string::npos) << target;
  }
  EXPECT_NE(response.find("\r\n\r\n{\"format\":\"stem-episode-record\"}"), std::string::npos)
      << response;
  ASSERT_EQ(rawStatus(running.port, "HEAD /ep/0/iterations.bin" + accept, &response), 200);
  EXPECT_NE(response.find("Content-Length: 7\r\n"), std::string::npos) << response;
  EXPECT_EQ(response.find("STEMREC"), std::string::npos) << "HEAD sent a body";
}

TEST(ViewServer, HasNoWriteEndpoints) {
  const Tree tree;
  Running running(tree);
  for (const char* method : {"POST", "PUT", "DELETE", "PATCH"}) {
    const std::string request = std::string(method) +
                                " /ep/0/new.json HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: "
                                "2\r\nConnection: close\r\n\r\n{}";
    EXPECT_EQ(rawStatus(running.port, request), 405) << method;
    EXPECT_EQ(rawStatus(running.port, std::string(method) +
                                          " /ep/0/record.json HTTP/1.1\r\nHost: x\r\n"
                                          "Content-Length: 0\r\nConnection: close\r\n\r\n"),
              405)
        << method;
  }
  EXPECT_FALSE(fs::exists(tree.root / "run/record/new.json"));
  EXPECT_TRUE(fs::exists(tree.root / "run/record/record.json"));
  std::stringstream text;
  text << std::ifstream(tree.root / "run/record/record.json").rdbuf();
  EXPECT_EQ(text.str(), "{\"format\":\"stem-episode-record\"}");
}

TEST(ViewServer, ListensOnLoopbackOnly) {
  const Tree tree;
  Running running(tree);
  // The kernel's socket table: the listening socket's local address must be 127.0.0.1.
  std::ifstream tcp("/proc/net/tcp");
  std::string line;
  char port_hex[8];
  std::snprintf(port_hex, sizeof(port_hex), "%04X", running.port);
  bool found = false;
  while (std::getline(tcp, line)) {
    std::istringstream fields(line);
    std::string sl, local, remote, state;
    fields >> sl >> local >> remote >> state;
    if (state != "0A" || local.substr(local.find(':') + 1) != port_hex) continue;  // LISTEN
    found = true;
    EXPECT_EQ(local.substr(0, local.find(':')), "0100007F") << "bound to " << local;
  }
  EXPECT_TRUE(found) << "no listening socket on port " << running.port;
  std::ifstream tcp6("/proc/net/tcp6");
  while (std::getline(tcp6, line)) {
    std::istringstream fields(line);
    std::string sl, local, remote, state;
    fields >> sl >> local >> remote >> state;
    EXPECT_FALSE(state == "0A" && local.substr(local.find(':') + 1) == port_hex)
        << "also listening on IPv6 " << local;
  }
  // Every non-loopback IPv4 address of this machine refuses the connection.
  ifaddrs* list = nullptr;
  ASSERT_EQ(::getifaddrs(&list), 0);
  int tried = 0;
  for (ifaddrs* a = list; a; a = a->ifa_next) {
    if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET) continue;
    sockaddr_in addr = *reinterpret_cast<sockaddr_in*>(a->ifa_addr);
    if ((ntohl(addr.sin_addr.s_addr) >> 24) == 127) continue;
    addr.sin_port = htons(static_cast<std::uint16_t>(running.port));
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    EXPECT_NE(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0)
        << "reachable on " << inet_ntoa(addr.sin_addr);
    ::close(fd);
    ++tried;
  }
  ::freeifaddrs(list);
  if (tried == 0) std::printf("note: no non-loopback IPv4 address to try\n");
  EXPECT_EQ(get(running.port, "/"), 200);  // while loopback works
}

TEST(ViewServer, BadPortIsAnError) {
  const Tree tree;
  ViewServer server({(tree.root / "run").string()}, (tree.root / "web").string());
  EXPECT_THROW(server.bind(70000), Error);
  Running running(tree);
  ViewServer second({(tree.root / "run").string()}, (tree.root / "web").string());
  EXPECT_THROW(second.bind(running.port), Error);  // in use
}

}  // namespace
}  // namespace stem::app
