#include "frame_assembler.h"

#include <cmath>
#include <sstream>

#include "stem/core/error.h"

namespace stem::ros1 {

void AssemblerConfig::validate() const {
  constexpr const char* kOwner = "AssemblerConfig";
  checkField(std::isfinite(max_odometry_offset_s) && max_odometry_offset_s >= 0, kOwner,
             "max_odometry_offset_s", max_odometry_offset_s, "must be >= 0 s");
  checkField(std::isfinite(max_odometry_age_s) && max_odometry_age_s >= max_odometry_offset_s,
             kOwner, "max_odometry_age_s", max_odometry_age_s, "must be >= max_odometry_offset_s");
  checkField(odometry_buffer >= 1, kOwner, "odometry_buffer", odometry_buffer, "must be >= 1");
  checkField(max_pending >= 1, kOwner, "max_pending", max_pending, "must be >= 1");
}

FrameAssembler::FrameAssembler(AssemblerConfig config) : config_(config) { config_.validate(); }

void FrameAssembler::addOdometry(const BodyState& state) {
  // Keep ascending order; an odometry message older than the newest is inserted in place.
  auto it = odometry_.end();
  while (it != odometry_.begin() && std::prev(it)->t_s > state.t_s) --it;
  odometry_.insert(it, state);
  while (odometry_.size() > config_.odometry_buffer) odometry_.pop_front();
}

void FrameAssembler::addDepth(double t_s, DepthImage depth) {
  if (isDone(t_s)) return;
  pending_[t_s].depth = std::move(depth);
}

void FrameAssembler::addLabels(double t_s, LabelImage labels) {
  if (isDone(t_s)) return;
  pending_[t_s].labels = std::move(labels);
}

void FrameAssembler::addBadImage(double t_s, std::string kind, std::string reason) {
  if (isDone(t_s)) return;
  pending_.erase(t_s);
  drop(t_s, std::move(kind), std::move(reason), early_);
}

void FrameAssembler::drop(double t_s, std::string kind, std::string reason, Output& out) {
  out.dropped.push_back({t_s, std::move(kind), std::move(reason)});
  done_.insert(t_s);
  while (done_.size() > 4 * config_.max_pending) done_.erase(done_.begin());
}

FrameAssembler::Output FrameAssembler::poll() {
  Output out = std::move(early_);
  early_ = {};
  while (pending_.size() > config_.max_pending) {
    drop(pending_.begin()->first, "queue",
         "more than " + std::to_string(config_.max_pending) +
             " image stamps waiting for their partner image or odometry; oldest dropped",
         out);
    pending_.erase(pending_.begin());
  }
  auto newerComplete = [&](double t_s) {
    for (auto it = pending_.upper_bound(t_s); it != pending_.end(); ++it) {
      if (it->second.depth && it->second.labels) return true;
    }
    return false;
  };
  for (auto it = pending_.begin(); it != pending_.end();) {
    const double t = it->first;
    Entry& entry = it->second;
    std::ostringstream why;
    if (!entry.depth || !entry.labels) {
      if (newerComplete(t)) {
        why << (entry.depth ? "no label image" : "no depth image") << " with stamp " << t
            << " s, and a newer complete image pair arrived";
        drop(t, entry.depth ? "missing-labels" : "missing-depth", why.str(), out);
        it = pending_.erase(it);
      } else {
        ++it;
      }
      continue;
    }
    if (!camera_) {
      drop(t, "no-camera-info", "no valid camera info received yet", out);
      it = pending_.erase(it);
      continue;
    }
    const CameraIntrinsics camera = camera_->image();
    if (!entry.depth->sameShape(camera.width, camera.height)) {
      why << "depth image is " << entry.depth->width() << " x " << entry.depth->height()
          << " but the camera info gives " << camera.width << " x " << camera.height
          << " (full size / binning " << camera_->stride << ")";
      drop(t, "size-mismatch-depth", why.str(), out);
      it = pending_.erase(it);
      continue;
    }
    if (!entry.labels->sameShape(*entry.depth)) {
      why << "label image is " << entry.labels->width() << " x " << entry.labels->height()
          << " but the depth image is " << entry.depth->width() << " x " << entry.depth->height();
      drop(t, "size-mismatch-labels", why.str(), out);
      it = pending_.erase(it);
      continue;
    }
    const BodyState* nearest = nullptr;
    for (const auto& state : odometry_) {
      if (!nearest || std::abs(state.t_s - t) < std::abs(nearest->t_s - t)) nearest = &state;
    }
    if (nearest && std::abs(nearest->t_s - t) <= config_.max_odometry_offset_s) {
      AssembledFrame frame;
      frame.t_s = t;
      frame.depth = std::move(*entry.depth);
      frame.labels = std::move(*entry.labels);
      frame.camera = camera;
      frame.stride = camera_->stride;
      frame.body = *nearest;
      out.frames.push_back(std::move(frame));
      done_.insert(t);
      it = pending_.erase(it);
      continue;
    }
    const bool stale = !odometry_.empty() && odometry_.back().t_s < t - config_.max_odometry_age_s;
    const bool passed =
        !odometry_.empty() && odometry_.back().t_s > t + config_.max_odometry_offset_s;
    if (stale || passed) {
      why << "stale odometry: the nearest odometry stamp is " << std::abs(nearest->t_s - t)
          << " s from the image stamp " << t << " s (at most " << config_.max_odometry_offset_s
          << " s)";
      drop(t, "stale-odometry", why.str(), out);
      it = pending_.erase(it);
      continue;
    }
    if (odometry_.empty() && newerComplete(t)) {
      drop(t, "no-odometry", "no valid odometry received yet", out);
      it = pending_.erase(it);
      continue;
    }
    break;  // odometry for this stamp may still arrive; newer frames wait behind it
  }
  while (done_.size() > 4 * config_.max_pending) done_.erase(done_.begin());
  return out;
}

}  // namespace stem::ros1
