#include "tipgrasp/perception/recording.hpp"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::perception {
namespace {

constexpr const char* kFormat = "tipgrasp-recording";
constexpr int kVersion = 1;

std::filesystem::path resolve(const std::filesystem::path& folder, const Json& frame, const char* key,
                              bool required, const std::string& where) {
  if (!frame.contains(key) || frame[key].is_null()) {
    if (required) throw FileError(describeMismatch(where + "." + key, "a file name", "nothing"));
    return {};
  }
  if (!frame[key].is_string())
    throw FileError(describeMismatch(where + "." + key, "a file name", frame[key].dump()));
  const auto p = folder / frame[key].get<std::string>();
  if (!std::filesystem::is_regular_file(p))
    throw FileError(describeMismatch(where + "." + key, "an existing file", p.string() + " is missing"));
  return p;
}

std::string frameName(std::size_t i) {
  std::ostringstream o;
  o << std::setw(6) << std::setfill('0') << i << ".png";
  return o.str();
}

}  // namespace

Recording Recording::load(const std::filesystem::path& folder) {
  const auto file = folder / "recording.json";
  if (!std::filesystem::is_directory(folder))
    throw FileError(describeMismatch(folder.string(), "a recording folder", "no such folder"));
  if (!std::filesystem::is_regular_file(file))
    throw FileError(
        describeMismatch(folder.string(), "a recording folder with recording.json", "a folder without it"));
  Json j;
  try {
    std::ifstream in(file);
    j = Json::parse(in);
  } catch (const std::exception& e) {
    throw FileError(describeMismatch(file.string(), "JSON", std::string("malformed JSON: ") + e.what()));
  }
  const std::string w = file.string();
  // Typed before compared: Json::value() throws nlohmann's type_error on a field of another type.
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() ||
      j["format"].get<std::string>() != kFormat)
    throw FileError(describeMismatch(w + ".format", std::string("\"") + kFormat + "\"",
                                     j.is_object() && j.contains("format") ? j["format"].dump() : "nothing"));
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<std::int64_t>() != kVersion)
    throw FileError(describeMismatch(w + ".version", std::to_string(kVersion),
                                     j.contains("version") ? j["version"].dump() : "nothing"));
  Recording r;
  r.folder = folder;
  try {
    if (!j.contains("intrinsics"))
      throw FileError(describeMismatch(w + ".intrinsics", "camera intrinsics", "nothing"));
    r.intrinsics = CameraIntrinsics::fromJson(j["intrinsics"], w + ".intrinsics");
    if (!j.contains("frames") || !j["frames"].is_array())
      throw FileError(describeMismatch(w + ".frames", "an array of frames", "nothing"));
    double last = -1e300;
    for (std::size_t i = 0; i < j["frames"].size(); ++i) {
      const Json& fj = j["frames"][i];
      const std::string fw = w + ".frames[" + std::to_string(i) + "]";
      if (!fj.is_object() || !fj.contains("t") || !fj["t"].is_number())
        throw FileError(describeMismatch(fw + ".t", "a timestamp in seconds", fj.dump()));
      RecordingFrame f;
      f.timestamp = fj["t"].get<double>();
      if (!(f.timestamp > last))
        throw FileError(describeMismatch(fw + ".t",
                                         "timestamps increasing (after " + std::to_string(last) + ")",
                                         std::to_string(f.timestamp)));
      last = f.timestamp;
      f.depth = resolve(folder, fj, "depth", true, fw);
      f.color = resolve(folder, fj, "color", false, fw);
      f.labels = resolve(folder, fj, "labels", false, fw);
      if (fj.contains("X_WC")) f.X_WC = poseFromJson(fj["X_WC"], fw + ".X_WC");
      if (fj.contains("X_WO")) {
        if (!fj["X_WO"].is_array())
          throw FileError(describeMismatch(fw + ".X_WO", "an array of poses", fj["X_WO"].dump()));
        for (std::size_t k = 0; k < fj["X_WO"].size(); ++k)
          f.X_WO.push_back(poseFromJson(fj["X_WO"][k], fw + ".X_WO[" + std::to_string(k) + "]"));
      }
      r.frames.push_back(f);
    }
    if (j.contains("ground_truth")) {
      const Json& g = j["ground_truth"];
      if (!g.is_object() || (g.contains("objects") && !g["objects"].is_array()))
        throw FileError(describeMismatch(w + ".ground_truth", "{\"objects\": [...], \"table\": {...}}",
                                         g.dump().substr(0, 80)));
      for (std::size_t i = 0; g.contains("objects") && i < g["objects"].size(); ++i) {
        const Json& o = g["objects"][i];
        const std::string ow = w + ".ground_truth.objects[" + std::to_string(i) + "]";
        if (!o.is_object() || !o.contains("id") || !o["id"].is_string() || !o.contains("label") ||
            !o["label"].is_number_integer() || !o.contains("X_WO"))
          throw FileError(describeMismatch(ow, "{\"id\", \"label\", \"X_WO\"}", o.dump()));
        r.objects.push_back(
            {o["id"].get<std::string>(), o["label"].get<int>(), poseFromJson(o["X_WO"], ow + ".X_WO")});
      }
      if (g.contains("table") && g["table"].is_object()) {
        const Json& t = g["table"];
        if (!t.contains("normal_W") || (t.contains("d") && !t["d"].is_number()))
          throw FileError(describeMismatch(
              w + ".ground_truth.table", "{\"normal_W\": [x, y, z], \"d\": metres}", t.dump().substr(0, 80)));
        r.table_W = std::make_pair(vector3FromJson(t["normal_W"], w + ".ground_truth.table.normal_W"),
                                   t.contains("d") ? t["d"].get<double>() : 0.0);
      }
    }
    for (std::size_t i = 0; i < r.frames.size(); ++i)
      if (!r.frames[i].X_WO.empty() && r.frames[i].X_WO.size() != r.objects.size())
        throw FileError(
            describeMismatch(w + ".frames[" + std::to_string(i) + "].X_WO",
                             "one pose per ground-truth object (" + std::to_string(r.objects.size()) + ")",
                             std::to_string(r.frames[i].X_WO.size()) + " poses"));
  } catch (const InvalidArgument& e) {
    throw FileError(e.what());
  } catch (const Json::exception& e) {  // a field of another type than the format says, not named above
    throw FileError(describeMismatch(w, "a recording.json of the tipgrasp-recording format",
                                     std::string("a field of another type: ") + e.what()));
  }
  return r;
}

Pose Recording::objectPose(std::size_t frame, std::size_t object) const {
  const auto& poses = frames.at(frame).X_WO;
  return poses.empty() ? objects.at(object).X_WO : poses.at(object);
}

Frame Recording::readFrame(std::size_t i) const {
  if (i >= frames.size())
    throw InvalidArgument(describeMismatch(
        "Recording::readFrame", "a frame index below " + std::to_string(frames.size()), std::to_string(i)));
  Frame f = readRgbdFrame(frames[i].depth, frames[i].color, intrinsics);
  f.timestamp = frames[i].timestamp;
  f.X_WC = frames[i].X_WC;
  f.origin = folder.string() + " frame " + std::to_string(i);
  return f;
}

LabelImage Recording::readLabels(std::size_t i) const {
  if (i >= frames.size() || frames[i].labels.empty())
    throw FileError(
        describeMismatch(folder.string() + " frame " + std::to_string(i), "a label image", "none"));
  return readLabelPng(frames[i].labels);
}

RecordingSource::RecordingSource(const std::filesystem::path& folder) : recording_(Recording::load(folder)) {}

std::optional<Frame> RecordingSource::next() {
  if (next_ >= recording_.frames.size()) return std::nullopt;
  return recording_.readFrame(next_++);
}

Json RecordingSource::describe() const {
  return Json{{"kind", "recording"},
              {"path", recording_.folder.string()},
              {"frames", recording_.frames.size()},
              {"intrinsics", recording_.intrinsics.toJson()}};
}

RecordingWriter::RecordingWriter(const std::filesystem::path& folder, const CameraIntrinsics& intrinsics)
    : folder_(folder), intrinsics_(intrinsics) {
  intrinsics.validate("RecordingWriter");
  std::error_code ec;
  for (const char* sub : {"depth", "color", "labels"}) std::filesystem::create_directories(folder / sub, ec);
  if (ec) throw FileError(describeMismatch(folder.string(), "a folder that can be created", ec.message()));
}

void RecordingWriter::addFrame(double t, const DepthImage& depth, const ColorImage& color,
                               const LabelImage& labels, const Pose& X_WC, const std::vector<Pose>& X_WO) {
  if (!(t > last_t_))
    throw InvalidArgument(describeMismatch(
        "RecordingWriter::addFrame", "a timestamp after " + std::to_string(last_t_), std::to_string(t)));
  if (depth.width != intrinsics_.width || depth.height != intrinsics_.height)
    throw InvalidArgument(describeMismatch("RecordingWriter::addFrame", "depth of the intrinsics' size",
                                           std::to_string(depth.width) + "x" + std::to_string(depth.height)));
  const std::string name = frameName(frames_.size());
  Json fj{{"t", t}, {"depth", "depth/" + name}};
  writeDepthPng(folder_ / "depth" / name, depth);
  if (!color.data.empty()) {
    writeColorPng(folder_ / "color" / name, color);
    fj["color"] = "color/" + name;
  }
  if (!labels.data.empty()) {
    writeLabelPng(folder_ / "labels" / name, labels);
    fj["labels"] = "labels/" + name;
  }
  fj["X_WC"] = toJson(X_WC);
  if (!X_WO.empty()) {
    Json poses = Json::array();
    for (const auto& X : X_WO) poses.push_back(toJson(X));
    fj["X_WO"] = poses;
  }
  frames_.push_back(fj);
  last_t_ = t;
}

void RecordingWriter::setGroundTruth(const std::vector<GroundTruthObject>& objects,
                                     const std::optional<std::pair<Eigen::Vector3d, double>>& table_W) {
  Json o = Json::array();
  for (const auto& g : objects) o.push_back(Json{{"id", g.id}, {"label", g.label}, {"X_WO", toJson(g.X_WO)}});
  ground_truth_ = Json{{"objects", o}};
  if (table_W) ground_truth_["table"] = Json{{"normal_W", toJson(table_W->first)}, {"d", table_W->second}};
}

void RecordingWriter::finish() {
  const Json j{{"format", kFormat},
               {"version", kVersion},
               {"units", "metres; depth PNGs in millimetres (0 = no return)"},
               {"frames_in",
                "world W: table top z = 0, z up; X_WC: camera optical frame (x right, y down, z forward)"},
               {"intrinsics", intrinsics_.toJson()},
               {"frames", frames_},
               {"ground_truth", ground_truth_}};
  const auto tmp = folder_ / "recording.json.tmp";
  {
    std::ofstream out(tmp);
    out << formatJson(j) << "\n";
    if (!out) throw FileError(describeMismatch(tmp.string(), "a writable file", "a write error"));
  }
  std::filesystem::rename(tmp, folder_ / "recording.json");
}

}  // namespace tipgrasp::perception
