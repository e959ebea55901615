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
  checkField(semantic_topic == "labels" || semantic_topic == "priority", kOwner, "semantic_topic",
             semantic_topic, "must be labels or priority");
}

void OdometryBuffer::add(const BodyState& state) {
  // Keep ascending order; an odometry message older than the newest is inserted in place.
  auto it = states_.end();
  while (it != states_.begin() && std::prev(it)->t_s > state.t_s) --it;
  states_.insert(it, state);
  while (states_.size() > config_.capacity) states_.pop_front();
}

PoseLookup OdometryBuffer::at(double t, bool newer_frame_waiting) const {
  PoseLookup out;
  const BodyState* nearest = nullptr;
  for (const auto& state : states_) {
    if (!nearest || std::abs(state.t_s - t) < std::abs(nearest->t_s - t)) nearest = &state;
  }
  if (nearest && std::abs(nearest->t_s - t) <= config_.max_offset_s) {
    out.status = PoseLookup::Status::kFound;
    out.body = *nearest;
    return out;
  }
  const bool stale = !states_.empty() && states_.back().t_s < t - config_.max_age_s;
  const bool passed = !states_.empty() && states_.back().t_s > t + config_.max_offset_s;
  if (stale || passed) {
    std::ostringstream why;
    why << "stale odometry: the nearest odometry stamp is " << std::abs(nearest->t_s - t)
        << " s from the image stamp " << t << " s (at most " << config_.max_offset_s << " s)";
    out.status = PoseLookup::Status::kDrop;
    out.kind = "stale-odometry";
    out.reason = why.str();
  } else if (states_.empty() && newer_frame_waiting) {
    out.status = PoseLookup::Status::kDrop;
    out.kind = "no-odometry";
    out.reason = "no valid odometry received yet";
  }
  return out;  // else wait: odometry for this stamp may still arrive
}

FrameAssembler::FrameAssembler(AssemblerConfig config, const PoseSource* poses)
    : config_(std::move(config)),
      odometry_(
          {config_.max_odometry_offset_s, config_.max_odometry_age_s, config_.odometry_buffer}),
      poses_(poses ? poses : &odometry_) {
  config_.validate();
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
             " image stamps waiting for their partner image or pose; oldest dropped",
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
        why << "no " << (entry.depth ? semanticName() : std::string("depth"))
            << " image with stamp " << t << " s, and a newer complete image pair arrived";
        drop(t, entry.depth ? "missing-" + config_.semantic_topic : "missing-depth", why.str(),
             out);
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
      why << semanticName() << " image is " << entry.labels->width() << " x "
          << entry.labels->height() << " but the depth image is " << entry.depth->width() << " x "
          << entry.depth->height();
      drop(t, "size-mismatch-" + config_.semantic_topic, why.str(), out);
      it = pending_.erase(it);
      continue;
    }
    const PoseLookup pose = poses_->at(t, newerComplete(t));
    if (pose.status == PoseLookup::Status::kFound) {
      AssembledFrame frame;
      frame.t_s = t;
      frame.depth = std::move(*entry.depth);
      frame.labels = std::move(*entry.labels);
      frame.camera = camera;
      frame.stride = camera_->stride;
      frame.body = pose.body;
      out.frames.push_back(std::move(frame));
      done_.insert(t);
      it = pending_.erase(it);
      continue;
    }
    if (pose.status == PoseLookup::Status::kDrop) {
      drop(t, pose.kind, pose.reason, out);
      it = pending_.erase(it);
      continue;
    }
    break;  // the pose of this stamp may still arrive; newer frames wait behind it
  }
  while (done_.size() > 4 * config_.max_pending) done_.erase(done_.begin());
  return out;
}

}  // namespace stem::ros1
