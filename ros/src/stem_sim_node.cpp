// stem_sim_node: the built-in simulator (stem::sim) on the topics of stem_node, so the whole search
// loop runs over ROS. It runs one sim::Episode configured exactly as `stem run` does
// (mission::episodeConfig) and, at every camera frame, publishes /clock, odometry, camera_info
// (full-resolution K, binning = render stride), depth (32FC1 [m]) and labels (mono16), and with
// ~publish_tf the body pose on /tf (world_frame -> body_frame; ~publish_odometry false leaves the
// odometry out, so a mission runs on TF alone); the vehicle
// tracks the latest trajectory received on `trajectory` (the planner's complete reference; the
// PoseStamped setpoints are for autopilots such as PX4 via mavros).
//
// Lock-step (~lockstep, default on): after publishing frame t the simulator waits (wall clock, at
// most ~ack_timeout_s) for stem_node's status with stamp t and for every trajectory announced up
// to it, so an episode is deterministic and independent of CPU load. Without lock-step frames go
// out at ~real_time_factor x real time and the vehicle follows whatever trajectory has arrived.
//
// At the end it prints the ground-truth metrics and writes them to ~result_file (JSON), then exits.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "conversions.h"
#include "sim_adapter.h"

namespace stem::ros1 {
namespace {

class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : nh_(nh) {
    SimParams params;
    params.scene = pnh.param<std::string>("scene", params.scene);
    params.method = pnh.param<std::string>("method", params.method);
    params.config = pnh.param<std::string>("config", "");
    params.seed = static_cast<std::uint64_t>(std::max(0, pnh.param<int>("seed", 0)));
    params.time_limit_s = pnh.param<double>("time_limit", 0.0);
    params.stop_on_target = pnh.param<bool>("stop_on_target", false);
    params.camera_rate_hz = pnh.param<double>("camera_rate_hz", params.camera_rate_hz);
    sim_ = std::make_unique<SimAdapter>(params);
    seed_ = params.seed;
    lockstep_ = pnh.param<bool>("lockstep", true);
    ack_timeout_s_ = pnh.param<double>("ack_timeout_s", 10.0);
    start_timeout_s_ = pnh.param<double>("start_timeout_s", 30.0);
    real_time_factor_ = pnh.param<double>("real_time_factor", 1.0);
    result_file_ = pnh.param<std::string>("result_file", "");
    const std::string trajectory_file = pnh.param<std::string>("trajectory_file", "");
    if (!trajectory_file.empty()) {
      trajectory_out_.open(trajectory_file);
      trajectory_out_.precision(9);
      trajectory_out_ << "t_s,x_m,y_m,z_m,yaw_rad,vx_m_s,vy_m_s,vz_m_s\n";
    }
    world_frame_ = pnh.param<std::string>("world_frame", "world");
    body_frame_ = pnh.param<std::string>("body_frame", "base_link");
    camera_frame_ = pnh.param<std::string>("camera_frame", "camera");
    publish_tf_ = pnh.param<bool>("publish_tf", false);
    publish_odometry_ = pnh.param<bool>("publish_odometry", true);

    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    if (publish_odometry_) odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry", 10);
    if (publish_tf_) tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 100);
    info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("camera_info", 10, true);
    depth_pub_ = nh_.advertise<sensor_msgs::Image>("depth", 5);
    labels_pub_ = nh_.advertise<sensor_msgs::Image>("labels", 5);
    trajectory_sub_ = nh_.subscribe("trajectory", 10, &SimNode::onTrajectory, this);
    status_sub_ = nh_.subscribe("status", 50, &SimNode::onStatus, this);
  }

  int run() {
    if (lockstep_ && !waitForPlanner()) return 2;
    wall_start_ = ros::WallTime::now();
    const SimResult result = sim_->run([this](const SimFrame& frame) { return onFrame(frame); });
    report(result);
    return 0;
  }

 private:
  void onTrajectory(const trajectory_msgs::MultiDOFJointTrajectoryConstPtr& msg) {
    std::vector<TrajectorySample> samples;
    ++trajectories_received_;
    if (auto why = decodeTrajectory(*msg, samples); !why.empty()) {
      ROS_WARN("stem_sim_node: trajectory ignored: %s", why.c_str());
      return;
    }
    latest_ = std::move(samples);
  }

  void onStatus(const diagnostic_msgs::DiagnosticArrayConstPtr& msg) {
    if (msg->status.empty()) return;
    Ack ack;
    ack.stamp = msg->header.stamp;
    for (const auto& kv : msg->status.front().values) {
      if (kv.key == "trajectory_seq") ack.trajectory_seq = std::stoull(kv.value);
      if (kv.key == "finished") ack.finished = kv.value == "1";
      if (kv.key == "frame") ack.frame = kv.value;
    }
    if (ack.frame == "ready") {
      ready_ = true;  // the camera info was accepted; not the answer to a frame
    } else {
      last_ack_ = ack;
    }
  }

  /// Waits for stem_node's subscriptions and publications, then for it to accept the camera info.
  bool waitForPlanner() {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(start_timeout_s_);
    std_msgs::Header header;
    header.frame_id = camera_frame_;
    bool sent_info = false;
    ros::WallTime next_check;
    while (ros::ok() && ros::WallTime::now() < deadline) {
      ros::spinOnce();
      if (!sent_info && ros::WallTime::now() >= next_check) {
        next_check = ros::WallTime::now() + ros::WallDuration(0.05);
        if (plannerConnected()) {
          info_pub_.publish(encodeCameraInfo(sim_->fullCamera(), sim_->stride(), header));
          sent_info = true;
        }
      }
      if (ready_) return true;
      ros::WallDuration(0.005).sleep();
    }
    ROS_ERROR(
        "stem_sim_node: stem_node did not connect and accept the camera info within %.1f s "
        "(it must subscribe to every sensor topic published here: camera_info, depth, "
        "labels%s%s)",
        start_timeout_s_, publish_odometry_ ? ", odometry" : "", publish_tf_ ? ", /tf" : "");
    return false;
  }

  /// True when the node publishing `status` (stem_node) subscribes to every sensor topic and every
  /// subscriber the master lists is connected to us (another subscriber, e.g. rosbag record,
  /// must not stand in for stem_node), and its status and trajectory reach us.
  bool plannerConnected() {
    if (status_sub_.getNumPublishers() == 0 || trajectory_sub_.getNumPublishers() == 0)
      return false;
    XmlRpc::XmlRpcValue args, result, payload;
    args[0] = ros::this_node::getName();
    if (!ros::master::execute("getSystemState", args, result, payload, true)) return false;
    auto nodesOf = [&](int kind, const std::string& topic) {
      std::vector<std::string> nodes;
      for (int i = 0; i < payload[kind].size(); ++i) {
        if (static_cast<std::string>(payload[kind][i][0]) != topic) continue;
        for (int j = 0; j < payload[kind][i][1].size(); ++j) {
          nodes.push_back(static_cast<std::string>(payload[kind][i][1][j]));
        }
      }
      return nodes;
    };
    const std::vector<std::string> planners = nodesOf(0, status_sub_.getTopic());
    std::vector<const ros::Publisher*> sensors = {&info_pub_, &depth_pub_, &labels_pub_};
    if (publish_odometry_) sensors.push_back(&odom_pub_);
    if (publish_tf_) sensors.push_back(&tf_pub_);
    for (const ros::Publisher* pub : sensors) {
      const std::vector<std::string> subscribers = nodesOf(1, pub->getTopic());
      const bool has_planner =
          std::any_of(subscribers.begin(), subscribers.end(), [&](const auto& n) {
            return std::find(planners.begin(), planners.end(), n) != planners.end();
          });
      if (!has_planner || pub->getNumSubscribers() < subscribers.size()) return false;
    }
    return true;
  }

  SimCommand onFrame(const SimFrame& frame) {
    const double t = frame.t_s;
    ++frames_;
    if (trajectory_out_.is_open()) {
      const Vec3& p = frame.pose.position_W;
      const Vec3& v = frame.velocity_W;
      trajectory_out_ << t << ',' << p.x() << ',' << p.y() << ',' << p.z() << ','
                      << frame.pose.yaw_rad << ',' << v.x() << ',' << v.y() << ',' << v.z() << '\n';
    }
    rosgraph_msgs::Clock clock;
    clock.clock = toStamp(t);
    clock_pub_.publish(clock);
    std_msgs::Header header;
    header.stamp = toStamp(t);
    header.frame_id = camera_frame_;
    if (publish_odometry_) {
      odom_pub_.publish(encodeOdometry(t, frame.pose, frame.velocity_W, world_frame_, body_frame_));
    }
    if (publish_tf_) {
      geometry_msgs::TransformStamped T_W_B;
      T_W_B.header.stamp = header.stamp;
      T_W_B.header.frame_id = world_frame_;
      T_W_B.child_frame_id = body_frame_;
      T_W_B.transform.translation.x = frame.pose.position_W.x();
      T_W_B.transform.translation.y = frame.pose.position_W.y();
      T_W_B.transform.translation.z = frame.pose.position_W.z();
      T_W_B.transform.rotation = yawToQuaternion(frame.pose.yaw_rad);
      tf2_msgs::TFMessage tf;
      tf.transforms.push_back(T_W_B);
      tf_pub_.publish(tf);
    }
    info_pub_.publish(encodeCameraInfo(sim_->fullCamera(), sim_->stride(), header));
    depth_pub_.publish(encodeDepth(*frame.depth, header));
    labels_pub_.publish(encodeLabels(*frame.labels, header));

    if (lockstep_) {
      waitForAck(header.stamp);
    } else {
      const double wall_t = t / real_time_factor_;
      const ros::WallTime due = wall_start_ + ros::WallDuration(wall_t);
      while (ros::ok() && ros::WallTime::now() < due) {
        ros::spinOnce();
        ros::WallDuration(0.001).sleep();
      }
      ros::spinOnce();
    }
    SimCommand command;
    if (latest_) {
      command.trajectory = std::move(latest_);
      latest_.reset();
    }
    command.finished = last_ack_ && last_ack_->finished;
    if (!ros::ok()) command.finished = true;
    return command;
  }

  /// Spins until the status of `stamp` and every trajectory it announces have arrived.
  void waitForAck(const ros::Time& stamp) {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(ack_timeout_s_);
    while (ros::ok()) {
      ros::spinOnce();
      if (last_ack_ && std::abs((last_ack_->stamp - stamp).toSec()) < 1e-6 &&
          trajectories_received_ >= last_ack_->trajectory_seq)
        return;
      if (ros::WallTime::now() > deadline) {
        ++ack_timeouts_;
        ROS_WARN("stem_sim_node: no status for frame %.3f s within %.1f s; going on",
                 stampSeconds(stamp), ack_timeout_s_);
        return;
      }
      ros::WallDuration(0.0002).sleep();
    }
  }

  void report(const SimResult& m) {
    nlohmann::json j;
    j["scene"] = sim_->sceneName();
    j["method"] = sim_->method();
    j["seed"] = seed_;
    j["status"] = m.status;
    j["target_found"] = m.target_found;
    j["time_to_target_s"] =
        m.time_to_target_s ? nlohmann::json(*m.time_to_target_s) : nlohmann::json();
    j["exploration_finished"] = m.exploration_finished;
    j["exploration_time_s"] =
        m.exploration_time_s ? nlohmann::json(*m.exploration_time_s) : nlohmann::json();
    j["sim_time_s"] = m.sim_time_s;
    j["frames"] = m.frames;
    j["path_length_m"] = m.path_length_m;
    j["collisions"] = m.collisions;
    j["lockstep"] = lockstep_;
    j["ack_timeouts"] = ack_timeouts_;
    j["trajectories_received"] = trajectories_received_;
    j["wall_time_s"] = (ros::WallTime::now() - wall_start_).toSec();
    std::cout << j.dump(2) << std::endl;
    if (!result_file_.empty()) {
      std::ofstream out(result_file_);
      out << j.dump(2) << "\n";
      if (!out) ROS_ERROR("stem_sim_node: cannot write %s", result_file_.c_str());
    }
  }

  struct Ack {
    ros::Time stamp;
    std::uint64_t trajectory_seq = 0;
    bool finished = false;
    std::string frame;
  };

  ros::NodeHandle nh_;
  std::unique_ptr<SimAdapter> sim_;
  bool lockstep_ = true, publish_tf_ = false, publish_odometry_ = true;
  double ack_timeout_s_ = 10.0, start_timeout_s_ = 30.0, real_time_factor_ = 1.0;
  std::string result_file_, world_frame_, body_frame_, camera_frame_;
  std::uint64_t seed_ = 0;
  ros::Publisher clock_pub_, odom_pub_, tf_pub_, info_pub_, depth_pub_, labels_pub_;
  ros::Subscriber trajectory_sub_, status_sub_;
  std::optional<std::vector<TrajectorySample>> latest_;  ///< received, not yet handed over
  std::uint64_t trajectories_received_ = 0;
  std::optional<Ack> last_ack_;
  bool ready_ = false;
  int frames_ = 0, ack_timeouts_ = 0;
  ros::WallTime wall_start_;
  std::ofstream trajectory_out_;  ///< ~trajectory_file: the flown pose per frame (as stem run)
};

}  // namespace
}  // namespace stem::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "stem_sim_node");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    stem::ros1::SimNode node(nh, pnh);
    const int rc = node.run();
    ros::shutdown();
    return rc;
  } catch (const std::exception& e) {
    ROS_FATAL("stem_sim_node: %s", e.what());
    return 1;
  }
}
