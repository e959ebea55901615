#include "markers.h"

#include <algorithm>
#include <cmath>

#include "conversions.h"

namespace stem::ros1 {
namespace {

using visualization_msgs::Marker;

Marker makeMarker(const std::string& ns, int type, double t_s, const std::string& frame) {
  Marker m;
  m.header.stamp = toStamp(t_s);
  m.header.frame_id = frame;
  m.ns = ns;
  m.id = 0;
  m.type = type;
  m.action = Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.color.a = 1.0;
  return m;
}

geometry_msgs::Point point(const Vec3& p) {
  geometry_msgs::Point out;
  out.x = p.x();
  out.y = p.y();
  out.z = p.z();
  return out;
}

std_msgs::ColorRGBA color(double r, double g, double b, double a = 1.0) {
  std_msgs::ColorRGBA c;
  c.r = static_cast<float>(r);
  c.g = static_cast<float>(g);
  c.b = static_cast<float>(b);
  c.a = static_cast<float>(a);
  return c;
}

}  // namespace

visualization_msgs::MarkerArray plannerMarkers(const PlannerView& view, const Pose& body,
                                               double t_s, const std::string& world_frame) {
  visualization_msgs::MarkerArray out;
  const double r = view.voxel_m;

  Marker occupied = makeMarker("occupied", Marker::CUBE_LIST, t_s, world_frame);
  occupied.scale.x = occupied.scale.y = occupied.scale.z = r;
  occupied.color = color(0.55, 0.55, 0.6);
  for (const Vec3& p : view.occupied) occupied.points.push_back(point(p));
  out.markers.push_back(std::move(occupied));

  Marker frontiers = makeMarker("frontiers", Marker::CUBE_LIST, t_s, world_frame);
  frontiers.scale.x = frontiers.scale.y = frontiers.scale.z = r;
  for (std::size_t i = 0; i < view.frontier.size(); ++i) {
    const double s = i < view.frontier_d.size() ? view.frontier_d[i] : 0.0;
    frontiers.points.push_back(point(view.frontier[i]));
    frontiers.colors.push_back(color(s, 0.2, 1.0 - s));
  }
  out.markers.push_back(std::move(frontiers));

  double max_gain = 0.0;
  for (const auto& node : view.nodes) max_gain = std::max(max_gain, node.gain);
  // One sphere per node (a SPHERE_LIST has a single size), diameter 0.08 m + 0.22 m * gain / max.
  int id = 1;
  for (const auto& node : view.nodes) {
    Marker m = makeMarker("viewpoints", Marker::SPHERE, t_s, world_frame);
    m.id = id++;
    const double s = max_gain > 0 ? node.gain / max_gain : 0.0;
    m.scale.x = m.scale.y = m.scale.z = 0.08 + 0.22 * s;
    m.pose.position = point(node.position_W);
    m.color = color(1.0, 0.8, 0.1, 0.8);
    out.markers.push_back(std::move(m));
  }
  // Remove the spheres of nodes that disappeared since the last publication.
  for (int k = id; k < id + 64; ++k) {
    Marker m = makeMarker("viewpoints", Marker::SPHERE, t_s, world_frame);
    m.id = k;
    m.action = Marker::DELETE;
    out.markers.push_back(std::move(m));
  }

  Marker tour = makeMarker("tour", Marker::LINE_STRIP, t_s, world_frame);
  tour.scale.x = 0.04;
  tour.color = color(0.1, 0.9, 0.3);
  tour.points.push_back(point(body.position_W));
  for (const auto& node : view.tour) tour.points.push_back(point(node.position_W));
  out.markers.push_back(std::move(tour));

  Marker objects = makeMarker("objects", Marker::LINE_LIST, t_s, world_frame);
  objects.scale.x = 0.03;
  objects.color = color(1.0, 0.2, 0.8);
  for (const AlignedBox& box : view.objects) {
    const Vec3 lo = box.min, hi = box.max;
    auto corner = [&](int k) {
      return Vec3(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    };
    for (int a = 0; a < 8; ++a)
      for (int bit : {1, 2, 4}) {
        if (a & bit) continue;
        objects.points.push_back(point(corner(a)));
        objects.points.push_back(point(corner(a | bit)));
      }
  }
  out.markers.push_back(std::move(objects));
  return out;
}

}  // namespace stem::ros1
