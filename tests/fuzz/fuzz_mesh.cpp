// Fuzz target: mesh files through assimp (stem::sim::loadMeshFile). The first byte picks the file
// extension (.obj .ply .stl .dae, the ones the scene loader accepts); the rest is the file.
//
// assimp runs in a child process of loadMeshFile, so its crashes become stem::Error, and its
// coverage does not reach libFuzzer: this target guides on stem's side (the PLY header check, the
// process protocol, the checks of the result) and checks that no input hurts the caller. The
// import limit stays below run-fuzz.sh's default per-input timeout of 1 s.

#include "fuzz_util.h"
#include "stem/sim/mesh_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {"obj", "ply", "stl", "dae"};
  const std::string path = stem::fuzz::writeScratchFile(
      std::string("mesh.") + kExtensions[data[0] % 4], data + 1, size - 1);
  stem::fuzz::expectParsesOrError(
      [&] { stem::sim::loadMeshFile(path, stem::sim::MeshImportLimits{0.5}); });
  return 0;
}
