// Every third-party library the project depends on links and answers a trivial call, so a
// broken install shows up here before it shows up in a module.
#include <assimp/version.h>
#include <ccd/ccd.h>
#include <fcl/fcl.h>
#include <glpk.h>
#include <gtest/gtest.h>
#include <libqhullcpp/Qhull.h>
#include <nlopt.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>
#include <yaml-cpp/yaml.h>

#include <assimp/Importer.hpp>

TEST(Dependencies, Glpk) { EXPECT_EQ(std::string(glp_version()).substr(0, 1), "5"); }

TEST(Dependencies, Qhull) {
  std::vector<double> pts = {0, 0, 1, 0, 0, 1, 1, 1, 0.5, 0.5};
  orgQhull::Qhull q;
  q.runQhull("", 2, 5, pts.data(), "Qt");
  EXPECT_EQ(q.vertexCount(), 4);
}

TEST(Dependencies, Fcl) {
  auto a = std::make_shared<fcl::Sphered>(1.0);
  auto b = std::make_shared<fcl::Sphered>(1.0);
  fcl::CollisionObjectd oa(a), ob(b, fcl::Transform3d(Eigen::Translation3d(3, 0, 0)));
  fcl::DistanceRequestd req;
  fcl::DistanceResultd res;
  fcl::distance(&oa, &ob, req, res);
  EXPECT_NEAR(res.min_distance, 1.0, 1e-9);
}

TEST(Dependencies, Ompl) {
  ompl::base::RealVectorStateSpace space(3);
  EXPECT_EQ(space.getDimension(), 3u);
  EXPECT_GE(OMPL_VERSION_VALUE, 1005000);  // Debian 12: 1.5.2 (its OMPL_VERSION string is empty)
}

TEST(Dependencies, Nlopt) {
  int major, minor, bugfix;
  nlopt_version(&major, &minor, &bugfix);
  EXPECT_EQ(major, 2);
}

TEST(Dependencies, Assimp) {
  Assimp::Importer importer;
  EXPECT_TRUE(importer.IsExtensionSupported(".obj"));
  EXPECT_GE(aiGetVersionMajor(), 5u);
}

TEST(Dependencies, Ccd) {
  ccd_t ccd;
  CCD_INIT(&ccd);
  EXPECT_GT(ccd.max_iterations, 0u);
}

TEST(Dependencies, YamlCpp) { EXPECT_EQ(YAML::Load("[1, 2]").size(), 2u); }
