// ROS bags of sensor_msgs/PointCloud2 through Debian's rosbag_storage (C++17: ROS 1 message headers do not
// compile as C++20). Built with TIPGRASP_WITH_ROSBAG.
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstring>
#include <limits>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/sensor_sources.hpp"

namespace tipgrasp::perception {
namespace {

const sensor_msgs::PointField* field(const sensor_msgs::PointCloud2& m, const std::string& name) {
  for (const auto& f : m.fields)
    if (f.name == name) return &f;
  return nullptr;
}

class RosbagSource : public FrameSource {
 public:
  RosbagSource(const std::filesystem::path& path, const std::string& topic) : path_(path) {
    if (!std::filesystem::is_regular_file(path))
      throw FileError(describeMismatch(path.string(), "a ROS bag file", "no such file"));
    try {
      bag_.open(path.string(), rosbag::bagmode::Read);
      const std::string type = "sensor_msgs/PointCloud2";
      rosbag::View all(bag_);
      for (const auto* c : all.getConnections())
        if (c->datatype == type && (topic.empty() || c->topic == topic)) {
          topic_ = c->topic;
          break;
        }
      if (topic_.empty()) {
        std::string have;
        for (const auto* c : all.getConnections())
          have += (have.empty() ? "" : ", ") + c->topic + " (" + c->datatype + ")";
        throw FileError(describeMismatch(path.string(),
                                         "a " + type + " topic" + (topic.empty() ? "" : " named " + topic),
                                         have.empty() ? "a bag without messages" : "topics " + have));
      }
      view_ = std::make_unique<rosbag::View>(bag_, rosbag::TopicQuery(topic_));
      size_ = view_->size();
      it_ = view_->begin();
    } catch (const rosbag::BagException& e) {
      throw FileError(
          describeMismatch(path.string(), "a readable ROS bag", std::string("a corrupt bag: ") + e.what()));
    }
  }

  std::optional<Frame> next() override {
    try {
      if (!view_ || it_ == view_->end()) return std::nullopt;
      const auto msg = it_->instantiate<sensor_msgs::PointCloud2>();
      const std::string where = path_.string() + " message " + std::to_string(index_) + " on " + topic_;
      ++it_;
      ++index_;
      if (!msg) throw FileError(describeMismatch(where, "a sensor_msgs/PointCloud2", "another type"));
      return toFrame(*msg, where);
    } catch (const rosbag::BagException& e) {
      throw FileError(
          describeMismatch(path_.string(), "a readable ROS bag", std::string("a corrupt bag: ") + e.what()));
    }
  }
  std::size_t size() const override { return size_; }
  Json describe() const override {
    return Json{{"kind", "rosbag"}, {"path", path_.string()}, {"topic", topic_}, {"messages", size_}};
  }

 private:
  static Frame toFrame(const sensor_msgs::PointCloud2& m, const std::string& where) {
    const auto *fx = field(m, "x"), *fy = field(m, "y"), *fz = field(m, "z");
    if (!fx || !fy || !fz || fx->datatype != sensor_msgs::PointField::FLOAT32 ||
        fy->datatype != sensor_msgs::PointField::FLOAT32 || fz->datatype != sensor_msgs::PointField::FLOAT32)
      throw FileError(describeMismatch(where, "float32 fields x, y, z", "a cloud without them"));
    if (m.is_bigendian) throw FileError(describeMismatch(where, "a little-endian cloud", "a big-endian one"));
    const std::size_t n = static_cast<std::size_t>(m.width) * m.height;
    if (m.point_step < 12 || m.row_step < m.width * m.point_step ||
        m.data.size() < static_cast<std::size_t>(m.row_step) * m.height)
      throw FileError(describeMismatch(where, std::to_string(n) + " points of data",
                                       std::to_string(m.data.size()) + " bytes"));
    const sensor_msgs::PointField* frgb = field(m, "rgb");
    if (!frgb) frgb = field(m, "rgba");
    Frame f;
    f.width = static_cast<int>(m.width);
    f.height = static_cast<int>(m.height);
    f.timestamp = m.header.stamp.toSec();
    f.origin = where;
    f.points_C.resize(3, static_cast<Eigen::Index>(n));
    if (frgb) f.rgb.resize(3 * n);
    for (std::uint32_t v = 0; v < m.height; ++v)
      for (std::uint32_t u = 0; u < m.width; ++u) {
        const std::uint8_t* p = m.data.data() + static_cast<std::size_t>(v) * m.row_step +
                                static_cast<std::size_t>(u) * m.point_step;
        const std::size_t i = static_cast<std::size_t>(v) * m.width + u;
        float xyz[3];
        std::memcpy(&xyz[0], p + fx->offset, 4);
        std::memcpy(&xyz[1], p + fy->offset, 4);
        std::memcpy(&xyz[2], p + fz->offset, 4);
        f.points_C.col(static_cast<Eigen::Index>(i)) = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
        if (!f.points_C.col(static_cast<Eigen::Index>(i)).allFinite())
          f.points_C.col(static_cast<Eigen::Index>(i)).setConstant(std::numeric_limits<float>::quiet_NaN());
        if (frgb) {
          std::uint32_t rgb = 0;
          std::memcpy(&rgb, p + frgb->offset, 4);
          f.rgb[3 * i] = static_cast<std::uint8_t>((rgb >> 16) & 0xff);
          f.rgb[3 * i + 1] = static_cast<std::uint8_t>((rgb >> 8) & 0xff);
          f.rgb[3 * i + 2] = static_cast<std::uint8_t>(rgb & 0xff);
        }
      }
    return f;
  }

  std::filesystem::path path_;
  rosbag::Bag bag_;
  std::string topic_;
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::size_t size_ = 0, index_ = 0;
};

}  // namespace

bool rosbagSupported() {
  return true;
}

std::unique_ptr<FrameSource> openRosbagSource(const std::filesystem::path& bag, const std::string& topic) {
  return std::make_unique<RosbagSource>(bag, topic);
}

}  // namespace tipgrasp::perception
