// A fingertip's contact model: the parts of its tip link that can touch the object.
//
// The hand file (or the URDF inference) gives every finger one sphere on its tip link. A real
// tip link is seldom a sphere: the LEAP hand's tip is a 30 mm pad whose fitted 10.5 mm sphere
// covers only its end, so wherever that sphere touches the side of an object, the rest of the
// pad is up to 3.5 mm inside it. The contact model here is the sphere together with the points
// of the tip link's collision geometry that stick out of it; whichever part is nearest the
// object touches it (metric/spec.md section 9 for each part: a point is a sphere of radius 0).
//
// Frames and units: parts in the tip link's frame; SI (m).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "tvmmp/geometry/hand.h"
#include "tvmmp/geometry/surface.h"

namespace tvmmp::geometry {

/// A sphere (radius 0: a point) rigidly on a finger's tip link, in that link's frame.
struct TipPart {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

/// Part 0 is the finger's own tip sphere; the others are points of the tip link's collision
/// shapes (their surfaces sampled kTipSpacing apart, at most one per cube of that side) that lie
/// more than kTipOutside outside that sphere and are outermost in some direction (within
/// kTipOutside of the shapes' support there: only those can be the deepest against a surface
/// that is flat or convex at the tip's scale), grouped into clusters (cubes of kTipCluster) so
/// that one distance query bounds a whole cluster. 3 mm apart, the points of a pad of radius
/// 10 mm stand at most 0.11 mm (s^2 / 8 r) inside the surface between them.
struct TipModel {
  struct Cluster {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0.0;     ///< every part of it within this of the centre [m]
    int first = 0, end = 0;  ///< its parts: parts[first, end)
  };
  std::vector<TipPart> parts;
  std::vector<Cluster> clusters;
};
constexpr double kTipSpacing = 3e-3;    ///< [m]
constexpr double kTipCluster = 9e-3;    ///< [m]
constexpr double kTipOutside = 0.2e-3;  ///< [m]: well inside the 0.5 mm penetration band
constexpr double kTipDeep = 5e-3;       ///< [m]

/// A tip's part (TipModel::parts) and its physical contact.
struct PartContact {
  int part = 0;
  SphereContact contact;
};

/// One model per finger of `hand`, in finger order.
std::vector<TipModel> TipModels(const Hand& hand);

/// The part of a tip nearest the surface (most negative distance when some part penetrates) and
/// its physical contact, with the tip link at `link_in_object` (its pose in the surface's frame).
/// `overlaps`: whether the tip link's geometry may be inside the object (false when a collision
/// query said it is not: then only parts outside and nearer than the sphere are looked for,
/// which is cheap). Parts more than kTipDeep inside are not looked for (their neighbours are
/// nearer the surface and deeper than the sphere).
///
/// `active` (optional): when it holds clusters, only those are looked at; when empty, every
/// cluster is, and those whose bound comes within `margin` of the nearest part's distance are
/// put in it (for repeated queries while the tip moves less than margin / 2).
PartContact NearestPart(const TipModel& model, const Surface& surface, const Eigen::Isometry3d& link_in_object,
                        bool overlaps = true, std::vector<int>* active = nullptr, double margin = 0.0);

}  // namespace tvmmp::geometry
