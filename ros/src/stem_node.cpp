// stem_node: the STEM search planner behind ROS 1 topics. A thin adapter: topics are decoded
// (conversions.h), paired into frames (frame_assembler.h) and given to one SearchPlanner; its
// trajectory, tour, markers and status are published. docs/ros.md lists topics and parameters.
//
// Subscribes: depth (sensor_msgs/Image 16UC1 mm or 32FC1 m), labels (mono8 / mono16 segmentation
// values) or, with ~semantic_input priority, priority (mono8 per-pixel priority 0 .. p_max),
// camera_info (sensor_msgs/CameraInfo, binning = image stride), and the body pose: odometry
// (nav_msgs/Odometry, pose of the body in the world frame) or, with ~pose_source tf, /tf and
// /tf_static (world_frame <- body_frame at the image stamp; velocity by finite difference).
// Publishes: trajectory (trajectory_msgs/MultiDOFJointTrajectory, on every new plan), setpoint
// (geometry_msgs/PoseStamped at ~setpoint_rate_hz), tour (nav_msgs/Path), markers
// (visualization_msgs/MarkerArray), status (diagnostic_msgs/DiagnosticArray, one per image stamp:
// searching / found / complete, what happened to the frame, per-stage timings).
//
// Every image stamp is answered by exactly one status message with that stamp (the simulator node
// steps in lock-step on it). Bad input is dropped with a reason, logged once per kind of problem.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2/buffer_core.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "conversions.h"
#include "frame_assembler.h"
#include "markers.h"
#include "planner_adapter.h"
#include "stem/core/error.h"
#include "tf_pose_source.h"

namespace stem::ros1 {
namespace {

/// Private parameters of stem_node; any other parameter under ~ is an error.
const std::set<std::string> kParameters = {"method",
                                           "config",
                                           "scene",
                                           "priorities",
                                           "labels_file",
                                           "map_bounds_min",
                                           "map_bounds_max",
                                           "exploration_min",
                                           "exploration_max",
                                           "seed",
                                           "stop_on_target",
                                           "camera_offset_B",
                                           "world_frame",
                                           "setpoint_rate_hz",
                                           "marker_period_s",
                                           "max_odometry_offset_s",
                                           "max_odometry_age_s",
                                           "pose_source",
                                           "body_frame",
                                           "max_tf_age_s",
                                           "tf_velocity_dt_s",
                                           "semantic_input"};

void checkParameterNames(const ros::NodeHandle& pnh) {
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  const std::string prefix = pnh.getNamespace() + "/";
  for (const auto& name : names) {
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string key = name.substr(prefix.size());
    if (kParameters.count(key.substr(0, key.find('/'))) == 0) {
      std::string accepted;
      for (const auto& k : kParameters) accepted += (accepted.empty() ? "" : ", ") + k;
      fail("unknown parameter ", name, " (accepted: ", accepted, ")");
    }
  }
}

Vec3 vec3Param(const ros::NodeHandle& pnh, const std::string& name, const Vec3& fallback) {
  std::vector<double> v;
  if (!pnh.getParam(name, v)) return fallback;
  if (v.size() != 3) fail("parameter ~", name, " must be a list of 3 numbers, got ", v.size());
  return Vec3(v[0], v[1], v[2]);
}

class StemNode {
 public:
  StemNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh) {
    checkParameterNames(pnh);
    PlannerParams params;
    params.method = pnh.param<std::string>("method", params.method);
    params.config = pnh.param<std::string>("config", "");
    params.scene = pnh.param<std::string>("scene", "");
    params.priorities = pnh.param<std::string>("priorities", "");
    params.labels_file = pnh.param<std::string>("labels_file", "");
    params.map_bounds = AlignedBox{vec3Param(pnh, "map_bounds_min", params.map_bounds.min),
                                   vec3Param(pnh, "map_bounds_max", params.map_bounds.max)};
    params.exploration_box =
        AlignedBox{vec3Param(pnh, "exploration_min", params.exploration_box.min),
                   vec3Param(pnh, "exploration_max", params.exploration_box.max)};
    params.seed = static_cast<std::uint64_t>(std::max(0, pnh.param<int>("seed", 0)));
    params.stop_on_target = pnh.param<bool>("stop_on_target", false);
    params.camera_offset_B = vec3Param(pnh, "camera_offset_B", params.camera_offset_B);
    semantic_topic_ = pnh.param<std::string>("semantic_input", "labels");
    if (semantic_topic_ != "labels" && semantic_topic_ != "priority") {
      fail("parameter ~semantic_input must be labels or priority, got '", semantic_topic_, "'");
    }
    params.priority_input = semantic_topic_ == "priority";
    planner_ = std::make_unique<PlannerAdapter>(params);
    world_frame_ = pnh.param<std::string>("world_frame", "world");
    const std::string pose_source = pnh.param<std::string>("pose_source", "odometry");
    if (pose_source != "odometry" && pose_source != "tf") {
      fail("parameter ~pose_source must be odometry or tf, got '", pose_source, "'");
    }
    if (pose_source == "tf") {
      TfPoseConfig tf;
      tf.world_frame = world_frame_;
      tf.body_frame = pnh.param<std::string>("body_frame", tf.body_frame);
      tf.max_age_s = pnh.param<double>("max_tf_age_s", tf.max_age_s);
      tf.velocity_dt_s = pnh.param<double>("tf_velocity_dt_s", tf.velocity_dt_s);
      tf_source_ = std::make_unique<TfPoseSource>(tf_buffer_, tf);
      pose_text_ = "TF " + tf.world_frame + " <- " + tf.body_frame;
    }
    marker_period_s_ = pnh.param<double>("marker_period_s", 1.0);
    AssemblerConfig assembler;
    assembler.max_odometry_offset_s =
        pnh.param<double>("max_odometry_offset_s", assembler.max_odometry_offset_s);
    assembler.max_odometry_age_s =
        pnh.param<double>("max_odometry_age_s", assembler.max_odometry_age_s);
    assembler.semantic_topic = semantic_topic_;
    assembler_ = std::make_unique<FrameAssembler>(assembler, tf_source_.get());
    const double setpoint_rate_hz = pnh.param<double>("setpoint_rate_hz", 20.0);
    if (!(setpoint_rate_hz > 0 && setpoint_rate_hz <= 1000)) {
      fail("parameter ~setpoint_rate_hz must be in (0, 1000] Hz, got ", setpoint_rate_hz);
    }

    trajectory_pub_ =
        nh_.advertise<trajectory_msgs::MultiDOFJointTrajectory>("trajectory", 5, true);
    setpoint_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("setpoint", 10);
    tour_pub_ = nh_.advertise<nav_msgs::Path>("tour", 2, true);
    marker_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("markers", 2, true);
    status_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("status", 50);
    depth_sub_ = nh_.subscribe("depth", 5, &StemNode::onDepth, this);
    labels_sub_ = nh_.subscribe(semantic_topic_, 5, &StemNode::onSemantic, this);
    info_sub_ = nh_.subscribe("camera_info", 5, &StemNode::onCameraInfo, this);
    if (tf_source_) {
      tf_sub_ = nh_.subscribe("/tf", 100, &StemNode::onTf, this);
      tf_static_sub_ = nh_.subscribe("/tf_static", 100, &StemNode::onTfStatic, this);
    } else {
      odom_sub_ = nh_.subscribe("odometry", 50, &StemNode::onOdometry, this);
    }
    setpoint_timer_ =
        nh_.createTimer(ros::Duration(1.0 / setpoint_rate_hz), &StemNode::onSetpointTimer, this);
    ROS_INFO(
        "stem_node: method %s, %zu labels, target '%s', %s input, pose from %s, waiting for "
        "camera info",
        planner_->method().c_str(), planner_->labelCount(), planner_->target().c_str(),
        params.priority_input ? "priority image (0 .. p_max)" : "label image", pose_text_.c_str());
  }

 private:
  /// Logs a problem the first time its kind is seen (later ones are counted in the status).
  void warnOnce(const std::string& kind, const std::string& reason) {
    if (once_.first(kind))
      ROS_WARN("stem_node: %s (further '%s' problems are not logged)", reason.c_str(),
               kind.c_str());
  }

  void onDepth(const sensor_msgs::ImageConstPtr& msg) {
    DepthImage depth;
    const double t = stampSeconds(msg->header.stamp);
    if (auto why = decodeDepth(*msg, depth); !why.empty()) {
      assembler_->addBadImage(t, "bad-depth", why);
    } else {
      assembler_->addDepth(t, std::move(depth));
    }
    process();
  }

  /// The label image, or in priority mode the priority image.
  void onSemantic(const sensor_msgs::ImageConstPtr& msg) {
    LabelImage labels;
    const double t = stampSeconds(msg->header.stamp);
    const std::string why = planner_->priorityInput()
                                ? decodePriority(*msg, planner_->pMax(), labels)
                                : decodeLabels(*msg, labels);
    if (!why.empty()) {
      assembler_->addBadImage(t, "bad-" + semantic_topic_, why);
    } else {
      assembler_->addLabels(t, std::move(labels));
    }
    process();
  }

  void onCameraInfo(const sensor_msgs::CameraInfoConstPtr& msg) {
    CameraModel model;
    if (auto why = decodeCameraInfo(*msg, model); !why.empty()) {
      warnOnce("bad-camera-info", why);
      return;
    }
    if (planner_->started()) {
      const CameraIntrinsics& c = model.full;
      if (model.stride != camera_.stride || c.width != camera_.full.width ||
          c.height != camera_.full.height || c.fx != camera_.full.fx || c.fy != camera_.full.fy ||
          c.cx != camera_.full.cx || c.cy != camera_.full.cy) {
        warnOnce("camera-info-changed", "camera info changed after the planner started; ignored");
      }
      return;
    }
    camera_ = model;
    const CameraIntrinsics image = model.image();
    planner_->start(image, model.stride);
    assembler_->setCamera(model);
    ROS_INFO("stem_node: camera %d x %d (binning %d), planner started", image.width, image.height,
             model.stride);
    publishStatus(stampSeconds(msg->header.stamp), "ready", "", nullptr, false);
    process();
  }

  void onOdometry(const nav_msgs::OdometryConstPtr& msg) {
    BodyState state;
    if (auto why = decodeOdometry(*msg, state); !why.empty()) {
      ++bad_odometry_;
      warnOnce("bad-odometry", why);
      return;
    }
    assembler_->addOdometry(state);
    process();
  }

  void onTf(const tf2_msgs::TFMessageConstPtr& msg) { addTransforms(*msg, false); }
  void onTfStatic(const tf2_msgs::TFMessageConstPtr& msg) { addTransforms(*msg, true); }

  /// Checked transforms into the TF buffer (bad ones are counted and logged once), then frames
  /// waiting for TF are looked up again.
  void addTransforms(const tf2_msgs::TFMessage& msg, bool is_static) {
    for (const auto& transform : msg.transforms) {
      if (auto why = checkTransform(transform); !why.empty()) {
        ++bad_tf_;
        warnOnce("bad-tf", why + " (transform ignored)");
        continue;
      }
      tf_buffer_.setTransform(transform, "stem_node", is_static);
    }
    process();
  }

  void onSetpointTimer(const ros::TimerEvent&) {
    if (planner_->trajectory().empty()) return;
    const double t = stampSeconds(ros::Time::now());
    setpoint_pub_.publish(encodeSetpoint(planner_->trajectoryAt(t), t, world_frame_));
  }

  void process() {
    FrameAssembler::Output out = assembler_->poll();
    for (const auto& drop : out.dropped) {
      ++dropped_;
      warnOnce(drop.kind, "frame " + std::to_string(drop.t_s) + " s dropped: " + drop.reason);
      publishStatus(drop.t_s, "dropped", drop.reason, nullptr, false);
    }
    for (auto& frame : out.frames) integrate(frame);
  }

  void integrate(const AssembledFrame& frame) {
    PlannerFrame input;
    input.t_s = frame.t_s;
    input.depth = &frame.depth;
    input.labels = &frame.labels;
    input.T_W_B = frame.body.T_W_B;
    input.body = frame.body.pose;
    input.velocity_W = frame.body.velocity_W;
    const PlannerOutcome outcome = planner_->process(input);
    ++frames_;
    if (!outcome.message.empty()) {
      warnOnce("planner-" + outcome.frame, "frame " + std::to_string(frame.t_s) + " s " +
                                               outcome.frame + ": " + outcome.message);
    }
    // A new plan is published whenever a planning iteration ran (as `stem run` hands it over).
    if ((outcome.planned || trajectory_seq_ == 0) && !planner_->trajectory().empty()) {
      trajectory_pub_.publish(encodeTrajectory(planner_->trajectory(), world_frame_));
      ++trajectory_seq_;
      publishTour(frame, planner_->view());
    }
    if (marker_period_s_ > 0 &&
        (!last_markers_s_ || frame.t_s - *last_markers_s_ >= marker_period_s_ ||
         frame.t_s < *last_markers_s_)) {
      marker_pub_.publish(
          plannerMarkers(planner_->view(), frame.body.pose, frame.t_s, world_frame_));
      last_markers_s_ = frame.t_s;
    }
    publishStatus(frame.t_s, outcome.frame, outcome.message, &outcome.timings, outcome.planned);
  }

  void publishTour(const AssembledFrame& frame, const PlannerView& view) {
    nav_msgs::Path path;
    path.header.stamp = toStamp(frame.t_s);
    path.header.frame_id = world_frame_;
    auto add = [&](const Vec3& p, double yaw) {
      geometry_msgs::PoseStamped pose;
      pose.header = path.header;
      pose.pose.position.x = p.x();
      pose.pose.position.y = p.y();
      pose.pose.position.z = p.z();
      pose.pose.orientation = yawToQuaternion(yaw);
      path.poses.push_back(pose);
    };
    add(frame.body.pose.position_W, frame.body.pose.yaw_rad);
    for (const auto& node : view.tour) add(node.position_W, node.yaw_rad);
    tour_pub_.publish(path);
  }

  void publishStatus(double t_s, const std::string& frame, const std::string& reason,
                     const StageTimes* timings, bool planned) {
    diagnostic_msgs::DiagnosticArray array;
    array.header.stamp = toStamp(t_s);
    diagnostic_msgs::DiagnosticStatus status;
    status.name = "stem";
    status.hardware_id = "stem_node";
    const bool ok = frame == "integrated";
    status.level =
        ok ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN;
    status.message = planner_->searchState();
    auto value = [&](const std::string& key, const std::string& v) {
      diagnostic_msgs::KeyValue kv;
      kv.key = key;
      kv.value = v;
      status.values.push_back(kv);
    };
    auto number = [&](const std::string& key, double v) {
      std::ostringstream s;
      s.precision(17);
      s << v;
      value(key, s.str());
    };
    value("frame", frame);
    value("reason", reason);
    number("frames", frames_);
    number("dropped_frames", dropped_);
    number("bad_odometry", bad_odometry_);
    number("bad_tf", bad_tf_);
    number("trajectory_seq", static_cast<double>(trajectory_seq_));
    value("planned", planned ? "1" : "0");
    value("finished", planner_->finished() ? "1" : "0");
    number("rejected_frames", planner_->rejectedFrames());
    number("target_found_t_s", planner_->targetFoundTime().value_or(-1.0));
    number("planning_iterations", static_cast<double>(planner_->planningIterations()));
    if (timings) {
      for (std::size_t k = 0; k < kStageNames.size(); ++k) {
        number(std::string(kStageNames[k]) + "_ms", (*timings)[k]);
      }
    }
    array.status.push_back(status);
    status_pub_.publish(array);
  }

  ros::NodeHandle nh_;
  std::string world_frame_;
  std::string semantic_topic_ = "labels";  ///< labels or priority
  std::string pose_text_ = "odometry";
  tf2::BufferCore tf_buffer_;                ///< filled from /tf and /tf_static (pose_source tf)
  std::unique_ptr<TfPoseSource> tf_source_;  ///< null: poses from odometry
  double marker_period_s_ = 1.0;
  std::optional<double> last_markers_s_;
  CameraModel camera_;
  std::unique_ptr<FrameAssembler> assembler_;
  std::unique_ptr<PlannerAdapter> planner_;
  OnceFilter once_;
  std::uint64_t trajectory_seq_ = 0;
  int frames_ = 0, dropped_ = 0, bad_odometry_ = 0, bad_tf_ = 0;
  ros::Publisher trajectory_pub_, setpoint_pub_, tour_pub_, marker_pub_, status_pub_;
  ros::Subscriber depth_sub_, labels_sub_, info_sub_, odom_sub_, tf_sub_, tf_static_sub_;
  ros::Timer setpoint_timer_;
};

}  // namespace
}  // namespace stem::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "stem_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    stem::ros1::StemNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("stem_node: %s", e.what());
    return 1;
  }
  return 0;
}
