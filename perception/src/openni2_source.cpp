// A live OpenNI2 sensor (Kinect, Xtion) through PCL's OpenNI2Grabber. Built with TIPGRASP_WITH_OPENNI2.
#include <pcl/io/openni2_grabber.h>
#include <pcl/point_types.h>

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/sensor_sources.hpp"

namespace tipgrasp::perception {
namespace {

class OpenNI2Source : public FrameSource {
 public:
  explicit OpenNI2Source(const std::string& uri) : uri_(uri) {
    try {
      grabber_ = std::make_unique<pcl::io::OpenNI2Grabber>(uri);
    } catch (const std::exception& e) {
      throw FileError(describeMismatch("openni2:" + uri, "a connected OpenNI2 depth sensor",
                                       std::string("none answered (") + e.what() + ")"));
    }
    std::function<void(const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr&)> cb =
        [this](const pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr& c) {
          std::lock_guard<std::mutex> lock(mutex_);
          latest_ = c;
          ++received_;
          cv_.notify_all();
        };
    grabber_->registerCallback(cb);
    grabber_->start();
  }
  ~OpenNI2Source() override {
    if (grabber_) grabber_->stop();
  }
  std::optional<Frame> next() override {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, std::chrono::seconds(5), [&] { return received_ > consumed_; }))
      throw FileError(
          describeMismatch("openni2:" + uri_, "a frame within 5 s", "none: is the sensor streaming?"));
    consumed_ = received_;
    const auto c = latest_;
    lock.unlock();
    Frame f;
    f.width = static_cast<int>(c->width);
    f.height = static_cast<int>(c->height);
    f.points_C.resize(3, static_cast<Eigen::Index>(c->size()));
    f.rgb.resize(3 * c->size());
    for (std::size_t i = 0; i < c->size(); ++i) {
      f.points_C.col(static_cast<Eigen::Index>(i)) = (*c)[i].getVector3fMap();
      f.rgb[3 * i] = (*c)[i].r;
      f.rgb[3 * i + 1] = (*c)[i].g;
      f.rgb[3 * i + 2] = (*c)[i].b;
    }
    f.timestamp = 1e-6 * static_cast<double>(c->header.stamp);
    f.origin = "openni2:" + uri_;
    return f;
  }
  std::size_t size() const override { return 0; }
  Json describe() const override { return Json{{"kind", "openni2"}, {"device", uri_}}; }

 private:
  std::string uri_;
  std::unique_ptr<pcl::io::OpenNI2Grabber> grabber_;
  std::mutex mutex_;
  std::condition_variable cv_;
  pcl::PointCloud<pcl::PointXYZRGBA>::ConstPtr latest_;
  std::size_t received_ = 0, consumed_ = 0;
};

}  // namespace

bool openni2Supported() {
  return true;
}

std::unique_ptr<FrameSource> openOpenNI2Source(const std::string& device_uri) {
  return std::make_unique<OpenNI2Source>(device_uri);
}

}  // namespace tipgrasp::perception
