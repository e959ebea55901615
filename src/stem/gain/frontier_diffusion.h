#pragma once
// Frontier diffusion of the STEM paper ("Frontier Diffusion"): the semantic priorities of the
// priority map are diffused into the neighbouring frontier voxels by a 3D partial convolution with
// a Gaussian kernel (sigma voxels, size W), normalised over the valid (observed) voxels of the
// window only (Liu et al. 2018):
//
//   D(f) = sum_{n in W(f), P(n) observed} w(n - f) P(n) / sum_{n in W(f), P(n) observed} w(n - f),
//   w(d) = exp(-|d|^2 / (2 sigma^2)),  d an integer voxel offset with |d_x|, |d_y|, |d_z| <= W / 2,
//
// and D(f) = 1 when no voxel of the window is observed. With priorities in [1, p_max] the result is
// a weighted mean, hence in [1, p_max]; it is clamped there in any case. The diffusion is spatial:
// occupancy (walls) does not stop it (occlusion is handled by the viewpoint evaluation).
//
// DiffusionMode::kPaper (default): only the priority map feeds the convolution. The original
// implementation's recursive variant is available as the explicit DiffusionMode::kStemOriginal
// (stem_original.md section 2): the window excludes the centre, the input of a window voxel n is
// max(P(n), D(n)) and valid when >= 1 (so frontier values feed each other and spread along frontier
// surfaces over successive calls), voxels are processed in ascending address order updating D in
// place, and D <- 0.9 conv + 0.1 D_old (so a frontier without input approaches 1 from below:
// 0.9, 0.99, ...; D may then be < 1, which Phi's max(., 1) hides). Its height filter of window
// voxels (z <= 0) is not reproduced.
//
// D is stored per voxel of the grid geometry (one float, flat array, 4 bytes per voxel). A voxel
// that was never processed reads 1. Values are only recomputed for the voxels passed to diffuse(),
// so frontier voxels outside the caller's local region keep their D.
//
// Thread-safety: none; owned and driven by the planning loop.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "stem/core/error.h"
#include "stem/core/grid.h"
#include "stem/core/paged_array.h"
#include "stem/core/types.h"
#include "stem/map/priority_grid.h"

namespace stem::gain {

/// Which diffusion rule (see the file comment).
enum class DiffusionMode : std::uint8_t { kPaper, kStemOriginal };
std::string_view toString(DiffusionMode mode);
/// "paper" / "stem_original"; throws stem::Error naming `where` otherwise.
DiffusionMode parseDiffusionMode(std::string_view name,
                                 std::string_view where = "DiffusionConfig.mode");

/// Parameters of the frontier diffusion. Defaults: the paper's table (sigma 2, W 5, p_max 8).
struct DiffusionConfig {
  double sigma_voxels = 2.0;  ///< Gaussian spread [voxels], > 0 and finite
  int window = 5;             ///< kernel size W [voxels] per axis, odd, in [1, 31]
  double p_max = 8.0;         ///< upper bound of D, >= 1 (the priority map's p_max)
  /// Half extent [m] per axis of the local region around the drone in which frontier voxels are
  /// re-diffused each iteration (SemanticGain). Default: the 3 m sensor range plus 0.5 m, so every
  /// frontier voxel whose window can contain a voxel observed in this frame is covered. Each >= 0.
  Vec3 local_half_extent_m = Vec3::Constant(3.5);
  /// A recomputed D replaces the stored one (and the voxel is reported as changed) only when they
  /// differ by more than this; the stored D is therefore within this of the exact value. >= 0.
  double change_tolerance = 1e-4;
  DiffusionMode mode = DiffusionMode::kPaper;

  /// Throws stem::Error naming DiffusionConfig.<field>, its value and the accepted range.
  void validate() const;
  int halfWindow() const { return window / 2; }
};

/// Result counters of one FrontierDiffusion::diffuse call.
struct DiffusionStats {
  std::int64_t voxels_processed = 0;      ///< addresses recomputed
  std::int64_t voxels_changed = 0;        ///< of which D changed by more than change_tolerance
  std::int64_t voxels_without_input = 0;  ///< of which no observed voxel lay in the window (D = 1)
};

class FrontierDiffusion {
 public:
  /// Value of D for a voxel without any observed voxel in its window, and of unprocessed voxels.
  static constexpr double kMinValue = 1.0;

  /// Allocates one float per voxel of `geometry`. Validates the config (throws stem::Error).
  FrontierDiffusion(const DiffusionConfig& config, const GridGeometry& geometry);

  const DiffusionConfig& config() const { return config_; }
  const GridGeometry& geometry() const { return geometry_; }

  /// Recomputes and stores D for every address in `voxels` (frontier voxels, normally the ones in
  /// the local region; duplicates are harmless). Addresses whose D changed by more than
  /// change_tolerance are appended to `changed` when it is not null. `priorities` must have the
  /// same geometry (throws stem::Error otherwise); addresses outside the grid throw. Work: W^3
  /// lookups per address, independent of the map size.
  void diffuse(const map::PriorityGrid& priorities, std::span<const VoxelAddress> voxels,
               std::vector<VoxelAddress>* changed = nullptr);
  const DiffusionStats& lastStats() const { return stats_; }

  /// The partial convolution at voxel `i` from `priorities` (not stored), in [1, p_max]. The voxel
  /// need not be a frontier; indices outside the grid are allowed (out-of-map window voxels are
  /// simply not valid).
  double convolve(const map::PriorityGrid& priorities, const Index3& i) const;

  /// The kStemOriginal rule at voxel `i` before temporal smoothing (not stored): weighted mean of
  /// max(P(n), D(n)) over the window without its centre, counting inputs >= 1; 1 without input.
  double convolveOriginal(const map::PriorityGrid& priorities, const Index3& i) const;

  /// Stored D(f) of a voxel, in [1, p_max] for kPaper (kStemOriginal: in (0, p_max]); 1 for voxels
  /// never processed. Address must be in the
  /// grid.
  double value(VoxelAddress a) const {
    STEM_ASSERT(a >= 0 && a < geometry_.numVoxels(), "voxel address outside the map");
    const float v = values_.get(a);
    return v == 0.0f ? kMinValue : static_cast<double>(v);
  }
  /// Bytes held by the per-voxel D values (pages written so far and the page table).
  std::size_t voxelMemoryBytes() const { return values_.memoryBytes(); }
  /// Forgets the stored D of a voxel (it reads 1 again), e.g. when it stops being a frontier.
  void reset(VoxelAddress a);

  /// Index box of the local region around `center_W` (config().local_half_extent_m), clipped to the
  /// grid. Throws stem::Error for a non-finite centre.
  IndexBox localBox(const Vec3& center_W) const;

  /// Kernel weight for an integer offset (unnormalised Gaussian; 0 outside the window).
  double weight(const Index3& offset) const;

 private:
  DiffusionConfig config_;
  GridGeometry geometry_;
  PagedArray<float> values_;  ///< per voxel; 0 = never processed (reads 1)
  void diffuseOriginal(const map::PriorityGrid& priorities, std::span<const VoxelAddress> voxels,
                       std::vector<VoxelAddress>* changed);
  double rawAt(VoxelAddress a) const { return static_cast<double>(values_.get(a)); }

  /// Window offsets (index and address) with their weights, for the interior fast path.
  std::vector<Index3> offsets_;
  std::vector<VoxelAddress> address_offsets_;
  std::vector<double> weights_;
  std::vector<VoxelAddress> order_;  ///< scratch of diffuseOriginal
  DiffusionStats stats_;
};

}  // namespace stem::gain
