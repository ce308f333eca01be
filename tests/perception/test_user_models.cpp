// A user's own objects for one run (--model NAME=PATH[:unit]): the form parsed and refused, a mesh in
// millimetres and a PCD point-cloud model recognized in simulated scenes of the catalog object they copy
// (same file coordinates, so the ground-truth pose is theirs), names given twice refused.
#include <gtest/gtest.h>

#include "perception_test_support.hpp"
#include "tipgrasp/core/error.hpp"
#include "tipgrasp/perception/cloud_io.hpp"
#include "tipgrasp/perception/perceive.hpp"
#include "tipgrasp/perception/user_models.hpp"

namespace {

using namespace tipgrasp;
using namespace tipgrasp::perception;

TEST(UserModels, ParsesNamePathAndUnitAndRefusesOtherForms) {
  const UserModel a = parseUserModel("mug=/data/scans/mug.ply");
  EXPECT_EQ(a.name, "mug");
  EXPECT_EQ(a.file, "/data/scans/mug.ply");
  EXPECT_EQ(a.unit_scale, 1.0);
  const UserModel b = parseUserModel("part=relative/part.stl:mm");
  EXPECT_EQ(b.file, "relative/part.stl");
  EXPECT_DOUBLE_EQ(b.unit_scale, 0.001);
  EXPECT_DOUBLE_EQ(parseUserModel("p=x.pcd:cm").unit_scale, 0.01);
  for (const std::string bad : {"mug.ply", "=mug.ply", "mug=", "mug=mug.ply:furlong"}) {
    try {
      parseUserModel(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("NAME=PATH[:UNIT]"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(loadUserModel(parseUserModel("gone=/nonexistent/gone.stl")), FileError);
}

// Recognizes the scene's only object with a library of the one user model; its ADD-S to the truth, or
// infinity if it was not recognized as `name`.
double recognizedAddS(const std::vector<UserModel>& models, const std::string& catalog_object,
                      std::uint64_t seed) {
  const auto lib = ObjectLibrary::build(test::catalog(), {"box"}, {}, models);
  const auto s = test::renderScene({catalog_object}, seed);
  PerceptionOptions po;
  po.build_scene_map = false;
  const auto r = perceive(s.frame, &lib, po);
  EXPECT_EQ(r.objects.size(), 1u);
  for (const auto& o : r.objects)
    if (o.recognition.id == models.front().name) {
      const auto& pts = lib.model(models.front().name).surfacePoints();
      return addS(pts.leftCols(std::min<Eigen::Index>(2000, pts.cols())),
                  s.X_WC.inverse() * s.scene.objects[0].X_WO, o.recognition.X_CO);
    }
  return std::numeric_limits<double>::infinity();
}

TEST(UserModels, AMillimetreMeshNeedsItsUnitAndIsThenRecognized) {
  const std::string file = std::string(TIPGRASP_DATA_DIR) + "/objects/glue_mm.stl";
  try {
    loadUserModel(parseUserModel("myglue=" + file));
    ADD_FAILURE() << "a millimetre mesh loaded as metres";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("mm"), std::string::npos) << e.what();
  }
  EXPECT_LT(recognizedAddS({parseUserModel("myglue=" + file + ":mm")}, "glue", 41), 0.01);
}

TEST(UserModels, APcdScanIsRecognizedWithEstimatedOutwardNormals) {
  // The crayola box's surface samples written as an unorganized PCD in millimetres, with NaN points in it.
  const auto crayola = test::catalog().loadObject("crayola");
  const auto dir = test::tempDir("usermodel");
  Frame f;
  const Eigen::Index n = crayola.surfacePoints().cols();
  f.points_C.resize(3, n + 10);
  f.points_C.leftCols(n) = (1000.0 * crayola.surfacePoints()).cast<float>();
  f.points_C.rightCols(10).setConstant(std::numeric_limits<float>::quiet_NaN());
  f.width = static_cast<int>(f.points_C.cols());
  f.height = 1;
  writePcd(dir / "crayola_mm.pcd", f);
  const auto model = loadUserModel(parseUserModel("mycrayola=" + (dir / "crayola_mm.pcd").string() + ":mm"));
  EXPECT_FALSE(model.hasMesh());
  EXPECT_NEAR(model.size().maxCoeff(), crayola.size().maxCoeff(), 1e-3);
  // Normals agree with the mesh's (outward) on almost every sample of this box-like scan.
  int agree = 0;
  for (Eigen::Index i = 0; i < model.surfacePoints().cols(); ++i) {
    const Eigen::Index k = crayola.nearestSurfaceSample(model.surfacePoints().col(i));
    agree += model.surfaceNormals().col(i).dot(crayola.surfaceNormals().col(k)) > 0.7;
  }
  EXPECT_GT(agree, 0.9 * model.surfacePoints().cols());
  EXPECT_LT(recognizedAddS({parseUserModel("mycrayola=" + (dir / "crayola_mm.pcd").string() + ":mm")},
                           "crayola", 42),
            0.01);
  // In metres the same file is 100 m across: refused, naming the unit.
  EXPECT_THROW(loadUserModel(parseUserModel("big=" + (dir / "crayola_mm.pcd").string())), FileError);
  std::filesystem::remove_all(dir);
}

TEST(UserModels, ANameGivenTwiceIsRefused) {
  const std::string file = std::string(TIPGRASP_DATA_DIR) + "/objects/glue_mm.stl";
  EXPECT_THROW(ObjectLibrary::build(test::catalog(), {"box"}, {}, {parseUserModel("box=" + file + ":mm")}),
               InvalidArgument);
}

}  // namespace
