#include "tf_pose_source.h"

#include <tf2/exceptions.h>

#include <cmath>
#include <sstream>

#include "stem/core/error.h"

namespace stem::ros1 {
namespace {

geometry_msgs::Pose toPose(const geometry_msgs::Transform& t) {
  geometry_msgs::Pose pose;
  pose.position.x = t.translation.x;
  pose.position.y = t.translation.y;
  pose.position.z = t.translation.z;
  pose.orientation = t.rotation;
  return pose;
}

}  // namespace

void TfPoseConfig::validate() const {
  constexpr const char* kOwner = "TfPoseConfig";
  checkField(!world_frame.empty(), kOwner, "world_frame", world_frame, "must not be empty");
  checkField(!body_frame.empty() && body_frame != world_frame, kOwner, "body_frame", body_frame,
             "must be non-empty and differ from world_frame");
  checkField(std::isfinite(max_age_s) && max_age_s >= 0, kOwner, "max_age_s", max_age_s,
             "must be >= 0 s");
  checkField(std::isfinite(velocity_dt_s) && velocity_dt_s >= 1e-6 && velocity_dt_s <= 10, kOwner,
             "velocity_dt_s", velocity_dt_s, "must be in [1e-6, 10] s");
}

TfPoseSource::TfPoseSource(const tf2::BufferCore& buffer, TfPoseConfig config)
    : buffer_(buffer), config_(std::move(config)) {
  config_.validate();
}

PoseLookup TfPoseSource::at(double t_s, bool newer_frame_waiting) const {
  PoseLookup out;
  const auto drop = [&](const char* kind, const std::string& reason) {
    out.status = PoseLookup::Status::kDrop;
    out.kind = kind;
    out.reason = reason;
    return out;
  };
  const std::string& W = config_.world_frame;
  const std::string& B = config_.body_frame;
  const std::string link = "TF " + W + " <- " + B;
  if (!(t_s >= 0) || t_s > 4e9) {
    std::ostringstream why;
    why << "image stamp " << t_s << " s cannot be looked up in TF";
    return drop("tf-lookup", why.str());
  }
  ros::Time stamp;
  stamp.fromSec(t_s);
  geometry_msgs::TransformStamped T;
  try {
    T = buffer_.lookupTransform(W, B, stamp);
  } catch (const tf2::TransformException& lookup_error) {
    geometry_msgs::TransformStamped latest;
    try {
      latest = buffer_.lookupTransform(W, B, ros::Time(0));
    } catch (const tf2::TransformException& e) {
      if (newer_frame_waiting) return drop("no-tf", "no " + link + " yet: " + e.what());
      return out;  // wait: TF may come up
    }
    const double latest_t = latest.header.stamp.toSec();
    std::ostringstream why;
    if (latest_t < t_s) {
      if (t_s - latest_t <= config_.max_age_s) return out;  // wait for TF to reach the stamp
      why << "stale " << link << ": the newest transform is at " << latest_t
          << " s, the image stamp " << t_s << " s (at most " << config_.max_age_s
          << " s older accepted)";
      return drop("stale-tf", why.str());
    }
    why << link << " at " << t_s << " s: " << lookup_error.what();
    return drop("tf-lookup", why.str());
  }
  BodyState state;
  if (auto why = decodePose(toPose(T.transform), "tf", state); !why.empty()) {
    return drop("bad-tf", link + ": " + why);
  }
  state.t_s = t_s;
  // Velocity: finite difference of the TF positions over velocity_dt_s (zero without history).
  const ros::Duration dt(config_.velocity_dt_s);
  if (stamp.toSec() >= config_.velocity_dt_s) {
    const ros::Time before = stamp - dt;
    try {
      const geometry_msgs::TransformStamped P = buffer_.lookupTransform(W, B, before);
      const auto& a = P.transform.translation;
      const Vec3 p_before(a.x, a.y, a.z);
      const Vec3 v = (state.pose.position_W - p_before) / (stamp - before).toSec();
      if (v.allFinite()) state.velocity_W = v;
    } catch (const tf2::TransformException&) {
      // no history before the stamp: zero velocity
    }
  }
  out.status = PoseLookup::Status::kFound;
  out.body = state;
  return out;
}

std::string checkTransform(const geometry_msgs::TransformStamped& transform) {
  if (transform.header.frame_id.empty() || transform.child_frame_id.empty()) {
    return "tf: empty frame_id or child_frame_id";
  }
  BodyState unused;
  return decodePose(toPose(transform.transform),
                    "tf " + transform.header.frame_id + " -> " + transform.child_frame_id, unused);
}

}  // namespace stem::ros1
