#include "tvmmp/planner/object.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "tvmmp/error.h"
#include "tvmmp/geometry/simplify.h"
#include "tvmmp/yaml_fields.h"

namespace tvmmp::planner {

namespace fs = std::filesystem;

namespace {

bool IsYaml(const std::string& path) {
  const std::string e = fs::path(path).extension().string();
  return e == ".yaml" || e == ".yml";
}

void Finish(ObjectModel* o, double scale) {
  geometry::MeshLoadOptions opt;
  opt.scale = scale;
  o->mesh = geometry::LoadMesh(o->mesh_path, opt);
  if (const int turned = geometry::OrientShells(&o->mesh)) {
    o->notes.push_back("object '" + o->name + "': " + std::to_string(turned) +
                       " shell(s) of its mesh were inside out; turned outward");
  }
  o->properties = geometry::Analyze(o->mesh);
  if (!o->properties.closed || !o->properties.oriented) {
    throw Error(o->mesh_path +
                ": the mesh is not closed and consistently oriented, so it has no inside (the planner needs "
                "a volume and outward normals)");
  }
  o->surface = std::make_shared<geometry::Surface>(o->mesh);
  if (const std::optional<geometry::ClusteredMesh> copy = geometry::CollisionCopy(o->mesh, *o->surface)) {
    o->collision_mesh = std::make_shared<const geometry::TriangleMesh>(copy->mesh);
    o->collision = std::make_shared<geometry::MeshModel>(copy->mesh);
    o->collision_deviation = copy->deviation;
    std::ostringstream s;
    s << "object '" << o->name << "': " << o->mesh.triangles.size() << " triangles; collision queries use a copy of "
      << copy->mesh.triangles.size() << " (vertices clustered on a " << copy->cell * 1e3 << " mm grid, within "
      << copy->deviation * 1e3 << " mm of the surface); contact points, normals and edges come from the full mesh";
    o->notes.push_back(s.str());
  } else {
    o->collision = std::make_shared<geometry::MeshModel>(o->mesh);
  }
}

}  // namespace

ObjectModel LoadObject(const std::string& path, const std::string& objects_dir, double extra_scale) {
  {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
      throw Error(path + ": cannot open the object file (" + ec.message() + ")");
    if (!fs::exists(st)) throw Error(path + ": no such object file");
  }
  if (!(extra_scale > 0) || !std::isfinite(extra_scale))
    throw Error(path + ": scale " + std::to_string(extra_scale) + " must be positive");
  ObjectModel o;
  o.source = path;
  o.scale = extra_scale;
  o.name = fs::path(path).stem().string();
  std::string config = IsYaml(path) ? path : "";
  if (config.empty() && !objects_dir.empty() && fs::is_directory(objects_dir)) {
    // A shipped mesh takes its shipped config.
    for (const auto& e : fs::directory_iterator(objects_dir)) {
      if (!IsYaml(e.path().string())) continue;
      try {
        const YAML::Node n = yaml::LoadFile(e.path().string(), "object config");
        if (!n.IsMap() || !n["mesh"]) continue;
        const fs::path m = fs::path(e.path()).parent_path() / yaml::String(n["mesh"], "mesh");
        std::error_code ec;
        if (fs::exists(m) && fs::equivalent(m, path, ec)) config = e.path().string();
      } catch (const Error&) {
        // Not a shipped object config this mesh belongs to.
      } catch (const YAML::Exception&) {
      }
      if (!config.empty()) break;
    }
  }
  double scale = 1.0;
  double density = -1.0;
  o.mass = -1.0;
  o.friction = kDefaultFriction;
  if (config.empty()) {
    o.mesh_path = path;
  } else {
    const YAML::Node root = yaml::LoadFile(config, "object config");
    try {
      yaml::CheckKeys(root, "", {"format", "mesh", "mass", "density", "friction", "scale"});
      if (!root.IsMap()) yaml::Fail("(top level)", "expected a map with format, mesh, mass or density, friction");
      if (!root["format"] || !root["format"].IsScalar() || root["format"].Scalar() != "tvmmp-object/1")
        yaml::Fail("format", "expected 'tvmmp-object/1'");
      if (!root["mesh"]) yaml::Fail("mesh", "missing");
      o.mesh_path = (fs::path(config).parent_path() / yaml::String(root["mesh"], "mesh")).lexically_normal().string();
      if (root["mass"] && root["density"]) yaml::Fail("mass", "give mass or density, not both");
      if (root["mass"]) o.mass = yaml::Number(root["mass"], "mass");
      if (root["density"]) density = yaml::Number(root["density"], "density");
      if (root["friction"]) o.friction = yaml::Number(root["friction"], "friction");
      if (root["scale"]) scale = yaml::Number(root["scale"], "scale");
      if (root["mass"] && !(o.mass > 0)) yaml::Fail("mass", root["mass"].Scalar() + " must be positive");
      if (root["density"] && !(density > 0)) yaml::Fail("density", root["density"].Scalar() + " must be positive");
      if (!(o.friction > 0)) yaml::Fail("friction", root["friction"].Scalar() + " must be positive");
      if (!(scale > 0)) yaml::Fail("scale", root["scale"].Scalar() + " must be positive");
      if (!fs::exists(o.mesh_path)) yaml::Fail("mesh", "'" + o.mesh_path + "' does not exist");
    } catch (const Error& e) {
      throw Error(config + ": " + e.what());
    } catch (const YAML::Exception& e) {
      throw Error(config + ": " + yaml::Describe(e));
    }
    o.name = fs::path(config).stem().string();
    if (!root["mass"] && !root["density"]) density = kDefaultDensity;
    if (!root["friction"]) o.notes.push_back("object '" + o.name + "': no friction given, mu = 0.5");
  }
  try {
    Finish(&o, scale * extra_scale);
  } catch (const Error& e) {
    // The mesh is named in the message; the config that chose it (and its scale) is named too.
    if (config.empty()) throw;
    throw Error(config + ": mesh: " + e.what());
  }
  if (o.mass > 0 && extra_scale != 1.0) {
    o.mass *= extra_scale * extra_scale * extra_scale;
    o.notes.push_back("object '" + o.name + "': scaled by " + std::to_string(extra_scale) +
                      ", its mass by the cube (same density)");
  }
  const bool from_density = o.mass < 0;
  if (from_density) {
    if (density < 0) {
      density = kDefaultDensity;
      o.notes.push_back("object '" + o.name + "': no object config, density 500 kg/m^3 and mu 0.5 assumed");
    }
    o.mass = density * o.properties.volume;
  }
  // A hand holds grams to kilograms; beyond a tonne the wrenches overflow the LPs' scaling.
  constexpr double kMaxMass = 1000.0;
  if (!(o.mass > 0.0) || !(o.mass <= kMaxMass)) {
    char mass[32];
    std::snprintf(mass, sizeof mass, "%.6g", o.mass);
    throw Error((config.empty() ? path : config) + ": mass: " + mass + " kg" +
                (o.mass > kMaxMass
                     ? ", more than the " + std::to_string(static_cast<int>(kMaxMass)) + " kg a grasp may hold"
                     : ", must be positive") +
                (from_density ? " (density times the mesh's volume)" : ""));
  }
  return o;
}

}  // namespace tvmmp::planner
