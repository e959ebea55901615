#include "stem/sim/mesh_loader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "stem/core/error.h"

// Set by the sanitizer runtimes (and libFuzzer through them); null in a normal build.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

namespace stem::sim {

namespace {

bool isPlyType(std::string_view t) {
  static constexpr std::string_view kTypes[] = {
      "char", "uchar", "short", "ushort", "int",   "uint",   "float",   "double",
      "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  for (std::string_view k : kTypes)
    if (t == k) return true;
  return false;
}

/// A PLY file (it starts with "ply") must have a well-formed header within its first 64 KiB:
/// "format", "comment", "obj_info", "element NAME COUNT", "property TYPE NAME", "property list
/// TYPE TYPE NAME" lines up to "end_header". assimp 5.2's PLY reader does not return on some
/// malformed headers (two 200-byte files found by the fuzzer, with a NUL in the header or a
/// property of an unknown type, kept it busy for minutes), so such a file is refused before
/// assimp sees it.
void checkPlyHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(64 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.rfind("ply", 0) != 0) return;
  std::istringstream lines(head);
  std::string line;
  std::getline(lines, line);  // "ply"
  int number = 1;
  const auto bad = [&](const std::string& why) {
    fail(path, ": PLY header line ", number, ": ", why);
  };
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "comment" || keyword == "obj_info") continue;
    for (const char c : line) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u >= 0x7f) bad("a byte that is not printable ASCII");
    }
    if (keyword == "end_header") return;
    std::vector<std::string> rest;
    for (std::string w; words >> w;) rest.push_back(w);
    if (keyword == "format") {
      if (rest.size() != 2 || (rest[0] != "ascii" && rest[0] != "binary_little_endian" &&
                               rest[0] != "binary_big_endian")) {
        bad("expected 'format ascii|binary_little_endian|binary_big_endian VERSION'");
      }
    } else if (keyword == "element") {
      if (rest.size() != 2 || rest[1].find_first_not_of("0123456789") != std::string::npos) {
        bad("expected 'element NAME COUNT'");
      }
    } else if (keyword == "property") {
      const bool scalar = rest.size() == 2 && isPlyType(rest[0]);
      const bool list =
          rest.size() == 4 && rest[0] == "list" && isPlyType(rest[1]) && isPlyType(rest[2]);
      if (!scalar && !list) bad("expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
    } else {
      bad("unknown keyword '" + keyword + "'");
    }
  }
  fail(path, ": PLY header has no end_header within its first 64 KiB");
}

/// What the importer process sends back through its pipe: a status byte, then on success the vertex
/// and triangle counts (uint64) and the raw arrays; on failure the length (uint64) and the text of
/// the error message.
enum class ImportStatus : std::uint8_t { kOk = 0, kError = 1 };

/// Reads the file with assimp in this (the importer) process. Throws stem::Error on a bad file.
TriangleMesh importWithAssimp(const std::string& path) {
  namespace fs = std::filesystem;
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode) {
    fail(path, ": cannot read mesh: ", importer.GetErrorString());
  }
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  // assimp turns Collada files into y-up; Gazebo shows them z-up: rotate +90 degrees about x.
  Transform T = Transform::Identity();
  if (ext == ".dae") T.linear() = Eigen::AngleAxisd(kPi / 2, Vec3::UnitX()).toRotationMatrix();

  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const auto offset = static_cast<std::uint32_t>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      mesh.vertices.push_back(T * Vec3(p.x, p.y, p.z));
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.triangles.push_back(
          {face.mIndices[0] + offset, face.mIndices[1] + offset, face.mIndices[2] + offset});
    }
  }
  return mesh;
}

bool writeAll(int fd, const void* data, std::size_t size) {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

/// The importer process: imports, writes the result to `fd` and exits without running the
/// parent's exit handlers. Never returns.
[[noreturn]] void runImporter(const std::string& path, int fd) {
  // A crash here must end this process by its signal, without a core dump and without the crash
  // handlers or death hooks the parent installed (libFuzzer's would record the input as its own
  // crash).
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  for (const int sig : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT}) ::signal(sig, SIG_DFL);
  if (__sanitizer_set_death_callback != nullptr) __sanitizer_set_death_callback(nullptr);
  // Keep only stdin/stdout/stderr and the result pipe: another thread's importer pipe inherited
  // here would hold that importer's reader until this process exits.
  if (fd > 3) ::close_range(3, static_cast<unsigned>(fd) - 1, 0);
  ::close_range(static_cast<unsigned>(fd) + 1, ~0U, 0);
  bool ok = true;
  try {
    const TriangleMesh mesh = importWithAssimp(path);
    const ImportStatus status = ImportStatus::kOk;
    const std::uint64_t counts[2] = {mesh.vertices.size(), mesh.triangles.size()};
    ok = writeAll(fd, &status, 1) && writeAll(fd, counts, sizeof counts) &&
         writeAll(fd, mesh.vertices.data(), mesh.vertices.size() * sizeof(Vec3)) &&
         writeAll(fd, mesh.triangles.data(), mesh.triangles.size() * sizeof(mesh.triangles[0]));
  } catch (const std::exception& e) {
    const ImportStatus status = ImportStatus::kError;
    const std::string what = e.what();
    const std::uint64_t length = what.size();
    ok = writeAll(fd, &status, 1) && writeAll(fd, &length, sizeof length) &&
         writeAll(fd, what.data(), what.size());
  }
  ::_exit(ok ? 0 : 3);
}

/// Owns the importer process until it has been reaped; kills it if the parent gives up early.
class ImporterProcess {
 public:
  ImporterProcess(const std::string& path, int read_fd, pid_t pid)
      : path_(path), fd_(read_fd), pid_(pid) {}
  ImporterProcess(const ImporterProcess&) = delete;
  ImporterProcess& operator=(const ImporterProcess&) = delete;
  ~ImporterProcess() {
    if (fd_ >= 0) ::close(fd_);
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }

  /// Reads everything the importer writes until it closes the pipe, failing after the deadline.
  std::string readAll(std::chrono::steady_clock::time_point deadline, double limit_s) {
    std::string bytes;
    char buffer[1 << 16];
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        fail(path_, ": the mesh importer (assimp) did not finish within ", limit_s,
             " s; the file is malformed or too large (MeshImportLimits::time_limit_s)");
      }
      pollfd p{fd_, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
      if (ready < 0 && errno != EINTR) fail(path_, ": poll on the mesh importer failed");
      if (ready <= 0) continue;
      const ssize_t n = ::read(fd_, buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail(path_, ": reading from the mesh importer failed");
      if (n == 0) return bytes;
      bytes.append(buffer, static_cast<std::size_t>(n));
    }
  }

  /// Reaps the importer and fails unless it exited normally with status 0.
  void wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (WIFSIGNALED(status)) {
      const int sig = WTERMSIG(status);
      fail(path_, ": the mesh importer (assimp) crashed (signal ", sig, ", ", ::strsignal(sig),
           ") reading this file; it is malformed or not supported");
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      fail(path_, ": the mesh importer (assimp) failed (exit status ", WEXITSTATUS(status),
           ") reading this file; it is malformed or not supported");
    }
  }

 private:
  std::string path_;
  int fd_;
  pid_t pid_;
};

/// Decodes what the importer sent; every count is checked against the bytes that arrived.
TriangleMesh decodeImport(const std::string& path, const std::string& bytes) {
  std::size_t at = 0;
  const auto take = [&](void* out, std::size_t size) {
    if (bytes.size() - at < size) fail(path, ": the mesh importer sent a truncated result");
    if (size > 0) std::memcpy(out, bytes.data() + at, size);  // out is null for an empty array
    at += size;
  };
  ImportStatus status{};
  take(&status, 1);
  if (status == ImportStatus::kError) {
    std::uint64_t length = 0;
    take(&length, sizeof length);
    if (length > bytes.size() - at) fail(path, ": the mesh importer sent a truncated result");
    throw Error(bytes.substr(at, length));
  }
  if (status != ImportStatus::kOk) fail(path, ": the mesh importer sent an unknown status");
  std::uint64_t counts[2] = {0, 0};
  take(counts, sizeof counts);
  const std::size_t left = bytes.size() - at;
  if (counts[0] > left / sizeof(Vec3) || counts[1] > left / sizeof(std::array<std::uint32_t, 3>) ||
      counts[0] * sizeof(Vec3) + counts[1] * sizeof(std::array<std::uint32_t, 3>) != left) {
    fail(path, ": the mesh importer sent a result of the wrong size");
  }
  TriangleMesh mesh;
  mesh.vertices.resize(counts[0]);
  mesh.triangles.resize(counts[1]);
  take(mesh.vertices.data(), mesh.vertices.size() * sizeof(Vec3));
  take(mesh.triangles.data(), mesh.triangles.size() * sizeof(mesh.triangles[0]));
  return mesh;
}

}  // namespace

TriangleMesh loadMeshFile(const std::string& path, const MeshImportLimits& limits) {
  namespace fs = std::filesystem;
  checkField(std::isfinite(limits.time_limit_s) && limits.time_limit_s > 0, "MeshImportLimits",
             "time_limit_s", limits.time_limit_s, "must be finite and > 0");
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(path, ": mesh file not found");
  checkPlyHeader(path);

  // assimp runs in a child process: a crash or a hang on a hostile file becomes a stem::Error
  // here instead of taking this process down (docs/robustness.md).
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) fail(path, ": cannot create a pipe for the mesh importer");
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(limits.time_limit_s));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    fail(path, ": cannot start the mesh importer process");
  }
  if (pid == 0) {
    ::close(fds[0]);
    runImporter(path, fds[1]);
  }
  ::close(fds[1]);
  ImporterProcess importer(path, fds[0], pid);
  const std::string bytes = importer.readAll(deadline, limits.time_limit_s);
  importer.wait();
  TriangleMesh mesh = decodeImport(path, bytes);

  if (mesh.triangles.empty()) fail(path, ": mesh file has no triangles");
  for (const Vec3& v : mesh.vertices) {
    if (!v.allFinite()) fail(path, ": mesh has a non-finite vertex");
  }
  for (const auto& t : mesh.triangles) {
    for (const std::uint32_t i : t) {
      if (i >= mesh.vertices.size()) fail(path, ": mesh has a vertex index out of range");
    }
  }
  return mesh;
}

}  // namespace stem::sim
