// Talks to a running stem_node (started by bad_input_test.sh on a private roscore): publishes good
// and bad frames and checks that each image stamp is answered on the status topic, bad ones as
// "dropped" with the reason, and that good frames are integrated before and after the bad ones.

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_msgs/TFMessage.h>

#include <limits>
#include <map>
#include <optional>

#include "conversions.h"

namespace stem::ros1 {
namespace {

constexpr int kStride = 4;  // D455 848 x 480 published at 212 x 120

struct Status {
  std::string state, frame, reason;
  std::map<std::string, std::string> values;
};

class Client {
 public:
  /// `tf_priority`: stem_node runs with ~pose_source tf and ~semantic_input priority.
  explicit Client(bool tf_priority = false) : tf_priority_(tf_priority) {
    depth_ = nh_.advertise<sensor_msgs::Image>("depth", 5);
    labels_ = nh_.advertise<sensor_msgs::Image>(tf_priority ? "priority" : "labels", 5);
    info_ = nh_.advertise<sensor_msgs::CameraInfo>("camera_info", 5);
    if (tf_priority) {
      tf_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 20);
    } else {
      odom_ = nh_.advertise<nav_msgs::Odometry>("odometry", 20);
    }
    status_ = nh_.subscribe("status", 50, &Client::onStatus, this);
  }

  bool connect(double timeout_s) {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::ok() && ros::WallTime::now() < deadline) {
      ros::spinOnce();
      const ros::Publisher& pose = tf_priority_ ? tf_ : odom_;
      if (depth_.getNumSubscribers() && labels_.getNumSubscribers() && info_.getNumSubscribers() &&
          pose.getNumSubscribers() && status_.getNumPublishers())
        return true;
      ros::WallDuration(0.01).sleep();
    }
    return false;
  }

  /// The status of stamp t_s (waits up to 5 s wall time).
  std::optional<Status> await(double t_s) {
    const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(5.0);
    while (ros::ok() && ros::WallTime::now() < deadline) {
      ros::spinOnce();
      for (auto it = received_.begin(); it != received_.end(); ++it) {
        if (std::abs(it->first - t_s) < 1e-6) {
          Status s = it->second;
          received_.erase(it);
          return s;
        }
      }
      ros::WallDuration(0.002).sleep();
    }
    return std::nullopt;
  }

  void camera(double t_s) {
    info_.publish(encodeCameraInfo(CameraIntrinsics{}, kStride, header(t_s)));
  }
  /// Odometry goes over its own connection; settle() lets it arrive before the images (a real
  /// odometry stream at 100 Hz has no such gap).
  void odometry(double t_s, double x = -2.2) {
    odom_.publish(
        encodeOdometry(t_s, Pose{Vec3(x, -1.2, 0.8), 0.0}, Vec3::Zero(), "world", "base_link"));
    settle();
  }
  void settle() {
    ros::WallDuration(0.1).sleep();
    ros::spinOnce();
  }
  void nanOdometry(double t_s) {
    auto msg =
        encodeOdometry(t_s, Pose{Vec3(-2.2, -1.2, 0.8), 0.0}, Vec3::Zero(), "world", "base_link");
    msg.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
    odom_.publish(msg);
    settle();
  }
  /// The body pose on /tf (world -> base_link); settle() as for odometry.
  void tf(double t_s, double x = -2.2) {
    geometry_msgs::TransformStamped T;
    T.header.stamp = toStamp(t_s);
    T.header.frame_id = "world";
    T.child_frame_id = "base_link";
    T.transform.translation.x = x;
    T.transform.translation.y = -1.2;
    T.transform.translation.z = 0.8;
    T.transform.rotation = yawToQuaternion(0.0);
    tf2_msgs::TFMessage msg;
    msg.transforms.push_back(T);
    tf_.publish(msg);
    settle();
  }
  void nanTf(double t_s) {
    geometry_msgs::TransformStamped T;
    T.header.stamp = toStamp(t_s);
    T.header.frame_id = "world";
    T.child_frame_id = "base_link";
    T.transform.translation.x = std::numeric_limits<double>::quiet_NaN();
    T.transform.rotation = yawToQuaternion(0.0);
    tf2_msgs::TFMessage msg;
    msg.transforms.push_back(T);
    tf_.publish(msg);
    settle();
  }
  /// Depth and a priority image (mono8) of one value, or another encoding.
  void priority(double t_s, int value, const std::string& encoding = "mono8") {
    depth_.publish(encodeDepth(DepthImage(212, 120, 1.5f), header(t_s)));
    sensor_msgs::Image msg = encodePriority(PriorityMask(212, 120, 0), header(t_s));
    msg.data[212 * 60 + 100] = static_cast<std::uint8_t>(value);
    if (encoding != "mono8") msg = encodeLabels(LabelImage(212, 120, 1), header(t_s));
    labels_.publish(msg);
  }
  void images(double t_s, int w = 212, int h = 120, int lw = 212, int lh = 120) {
    depth_.publish(encodeDepth(DepthImage(w, h, 1.5f), header(t_s)));
    labels_.publish(encodeLabels(LabelImage(lw, lh, 0), header(t_s)));
  }
  void rawDepth(double t_s, const std::string& encoding) {
    sensor_msgs::Image msg = encodeDepth(DepthImage(212, 120, 1.5f), header(t_s));
    msg.encoding = encoding;
    depth_.publish(msg);
    labels_.publish(encodeLabels(LabelImage(212, 120, 0), header(t_s)));
  }
  void rawLabels(double t_s, const std::string& encoding) {
    depth_.publish(encodeDepth(DepthImage(212, 120, 1.5f), header(t_s)));
    sensor_msgs::Image msg = encodeDepth(DepthImage(212, 120, 1.0f), header(t_s));
    msg.encoding = encoding;
    labels_.publish(msg);
  }

 private:
  static std_msgs::Header header(double t_s) {
    std_msgs::Header h;
    h.stamp = toStamp(t_s);
    h.frame_id = "camera";
    return h;
  }
  void onStatus(const diagnostic_msgs::DiagnosticArrayConstPtr& msg) {
    if (msg->status.empty()) return;
    Status s;
    s.state = msg->status[0].message;
    for (const auto& kv : msg->status[0].values) s.values[kv.key] = kv.value;
    s.frame = s.values["frame"];
    s.reason = s.values["reason"];
    received_.emplace_back(stampSeconds(msg->header.stamp), s);
  }

  bool tf_priority_ = false;
  ros::NodeHandle nh_;
  ros::Publisher depth_, labels_, info_, odom_, tf_;
  ros::Subscriber status_;
  std::vector<std::pair<double, Status>> received_;
};

::testing::AssertionResult droppedFor(const std::optional<Status>& s, const std::string& reason) {
  if (!s) return ::testing::AssertionFailure() << "no status for the frame";
  if (s->frame != "dropped") return ::testing::AssertionFailure() << "frame " << s->frame;
  if (s->reason.find(reason) == std::string::npos)
    return ::testing::AssertionFailure() << "reason '" << s->reason << "' lacks '" << reason << "'";
  return ::testing::AssertionSuccess();
}

TEST(StemNodeBadInput, DropsBadFramesWithTheReasonAndKeepsRunning) {
  Client c;
  ASSERT_TRUE(c.connect(20.0)) << "stem_node did not connect";
  ros::WallDuration(0.3).sleep();

  // Images before any camera info.
  c.odometry(1.0);
  c.images(1.0);
  EXPECT_TRUE(droppedFor(c.await(1.0), "no valid camera info"));

  c.camera(0.0);
  const auto ready = c.await(0.0);
  ASSERT_TRUE(ready.has_value());
  EXPECT_EQ(ready->frame, "ready");

  c.odometry(2.0);
  c.images(2.0);
  auto good = c.await(2.0);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(good->frame, "integrated") << good->reason;

  c.odometry(3.0);
  c.rawDepth(3.0, "rgb8");
  EXPECT_TRUE(droppedFor(c.await(3.0), "encoding 'rgb8' not supported"));

  c.odometry(4.0);
  c.rawLabels(4.0, "32FC1");
  EXPECT_TRUE(droppedFor(c.await(4.0), "labels: encoding '32FC1' not supported"));

  c.odometry(5.0);
  c.images(5.0, 100, 50, 100, 50);
  EXPECT_TRUE(
      droppedFor(c.await(5.0), "depth image is 100 x 50 but the camera info gives 212 x 120"));

  c.odometry(6.0);
  c.images(6.0, 212, 120, 100, 50);
  EXPECT_TRUE(droppedFor(c.await(6.0), "label image is 100 x 50"));

  c.images(10.0);  // newest odometry is 4 s old
  EXPECT_TRUE(droppedFor(c.await(10.0), "stale odometry"));

  c.nanOdometry(11.0);
  c.images(11.0);
  const auto nan = c.await(11.0);
  EXPECT_TRUE(droppedFor(nan, "odometry"));
  ASSERT_TRUE(nan.has_value());
  EXPECT_EQ(nan->values.at("bad_odometry"), "1");

  c.odometry(12.0);
  c.rawDepth(12.0, "bgr8");  // the same kind of problem again: dropped, not logged again
  EXPECT_TRUE(droppedFor(c.await(12.0), "encoding 'bgr8' not supported"));

  c.odometry(13.0);
  c.images(13.0);
  good = c.await(13.0);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(good->frame, "integrated") << good->reason;
  EXPECT_EQ(good->values.at("dropped_frames"), "8");
  EXPECT_EQ(good->values.at("frames"), "2");
}

// stem_node with ~pose_source tf and ~semantic_input priority (bad_input_test.sh tf_priority).
TEST(StemNodeBadInputTfPriority, DropsBadTfAndPriorityImagesAndKeepsRunning) {
  Client c(true);
  ASSERT_TRUE(c.connect(20.0)) << "stem_node did not connect";
  ros::WallDuration(0.3).sleep();
  c.camera(0.0);
  const auto ready = c.await(0.0);
  ASSERT_TRUE(ready.has_value());
  EXPECT_EQ(ready->frame, "ready");

  c.tf(2.0);
  c.priority(2.0, 8);
  auto good = c.await(2.0);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(good->frame, "integrated") << good->reason;

  c.tf(3.0);
  c.priority(3.0, 9);  // above p_max = 8
  EXPECT_TRUE(droppedFor(c.await(3.0), "priority: 1 pixel(s) outside [0, 8] (first: 9 at u = 100"));

  c.tf(4.0);
  c.priority(4.0, 1, "mono16");
  EXPECT_TRUE(droppedFor(c.await(4.0), "priority: encoding 'mono16' not supported"));

  c.nanTf(5.0);  // ignored: the newest transform stays at 4 s
  c.priority(5.0, 1);
  const auto stale = c.await(5.0);
  EXPECT_TRUE(droppedFor(stale, "stale TF world <- base_link"));
  ASSERT_TRUE(stale.has_value());
  EXPECT_EQ(stale->values.at("bad_tf"), "1");

  c.priority(1.0, 1);  // before the oldest transform (2 s): TF cannot look it up
  EXPECT_TRUE(droppedFor(c.await(1.0), "TF world <- base_link at 1 s"));

  c.tf(6.0);
  c.priority(6.0, 3);
  good = c.await(6.0);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(good->frame, "integrated") << good->reason;
  EXPECT_EQ(good->values.at("dropped_frames"), "4");
  EXPECT_EQ(good->values.at("frames"), "2");
}

}  // namespace
}  // namespace stem::ros1

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_input_client", ros::init_options::AnonymousName);
  return RUN_ALL_TESTS();
}
