#pragma once
// Fitting collision bodies to mesh triangles (in the link's frame) so that every surface point is
// inside by at least a margin. Convex bodies contain a triangle when they contain its three
// vertices, so each single-body fit works on the vertices, exactly; a fit of several bodies gives
// each body whole triangles (a triangle goes to the body of its centroid's side), so the union
// still contains every triangle, and max_stickout certifies the result.
#include <functional>
#include <string>
#include <vector>

#include "kinematics/meshes/bodies.hpp"
#include "kinematics/meshes/stl.hpp"

namespace kinematics::meshes {

// Nelder-Mead on n parameters (the fits' outer search; deterministic).
std::vector<double> nelder_mead(const std::function<double(const std::vector<double>&)>& f,
                                const std::vector<double>& start, double step, int iterations);

// Volume of one body (a hull: its polytope swept by the radius, on a grid, approximately).
double body_volume(const Body& body);

// The smallest capsule found (local search from the principal axis and the frame's axes)
// containing every point by `margin`: for a given axis line and radius R the shortest segment is
// exact, [min_i(t_i + h_i), max_i(t_i - h_i)] with h_i = sqrt((R - margin)^2 - rho_i^2).
Body fit_capsule(const std::vector<Vec3>& points, double margin, const std::string& name, int link);

// The smallest-volume oriented box found (local search over rotations from the frame's axes and
// the principal axes): the points' bounds in the box's axes, grown by `margin`.
Body fit_box(const std::vector<Vec3>& points, double margin, const std::string& name, int link);

// A convex hull of at most max_vertices of the points, chosen greedily (each time the point
// farthest outside the current polytope), swept by radius = (largest distance of a point outside
// the polytope) + margin.
Body fit_hull(const std::vector<Vec3>& points, double margin, std::string name, int link,
              int max_vertices = kMaxHullVertices);

// Which shapes a fit may use.
enum class Family { kPrimitive, kHull };

// The best set of 1 or 2 bodies of a family for the triangles: one body; or two, split along the
// principal axis at 15..85 %, each taking the triangles whose centroid lies on its side, each the
// smaller of capsule and box (or a hull). Two bodies are kept only when their volumes sum to less
// than `two_body_gain` times the one body's.
std::vector<Body> fit_piece(const std::vector<Triangle>& triangles, double margin, Family family,
                            const std::string& name, int link, double two_body_gain = 0.8);

// Grows every body by `delta` (radius, half extents): the union's signed distance drops by at
// least delta everywhere (a box grown by delta contains the box swept by a ball of delta).
void grow(std::vector<Body>& bodies, double delta);

// Rounds for printing: coordinates to `quantum`, radii and half extents up to `quantum` after
// adding the largest coordinate shift, so that the rounded body contains the unrounded one.
Body rounded(const Body& body, double quantum);

}  // namespace kinematics::meshes
