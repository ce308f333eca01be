#include "tipgrasp/apps/grasp_commands.hpp"

#include <fstream>
#include <vector>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp::apps {

Json readContactsFile(const std::filesystem::path& file) {
  return readJsonFile(file, "contacts file");
}

Json qualityReport(const Json& input, const grasping::GraspQualityOptions& options) {
  if (!input.is_object() || !input.contains("contacts") || !input["contacts"].is_array())
    throw InvalidArgument(describeMismatch(
        "contacts file", "{\"contacts\": [{\"p\": [x,y,z], \"n\": [x,y,z]}, ...], \"com\": [x,y,z]}",
        input.dump().substr(0, 200)));
  if (!input.contains("com"))
    throw InvalidArgument(describeMismatch("contacts file", "a \"com\" (centre of mass, metres)", "none"));
  std::vector<Contact> contacts;
  for (std::size_t i = 0; i < input["contacts"].size(); ++i)
    contacts.push_back(contactFromJson(input["contacts"][i], "contacts[" + std::to_string(i) + "]"));
  const Eigen::Vector3d com = vector3FromJson(input["com"], "com");
  const auto q = grasping::computeQ1(contacts, com, options);
  return Json{{"q1", q.q1}, {"force_closure", q.force_closure}, {"params", grasping::toJson(options)}};
}

}  // namespace tipgrasp::apps
