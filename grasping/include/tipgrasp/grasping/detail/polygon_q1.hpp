#pragma once
// Exact Q1 of three contacts' friction pyramids without a general hull (behind computeQ1; here for its
// tests).
//
// Each contact's k edge wrenches are w_ij = A_i f_ij with A_i = [I; λ[p_i − c]×] (6 × 3) and the forces f_ij
// the vertices of a convex polygon O_i on a plane a_i·f = 1 that misses the origin. A hyperplane u·w = h of
// wrench space meets O_i where g_i·f = h, g_i = A_iᵀu, so a facet of the hull of the three polygons touches
// each in a face: a vertex, an edge, the whole polygon or nothing, and the faces' points span the facet (6
// affinely independent points). In g-coordinates a facet is g_i = h a_i + δ_i with δ_i in the face's normal
// cone (edge j: δ = β e_j, β ≥ 0, e_j ⟂ f_j, f_j+1; vertex j: δ = γ e_j−1 + γ' e_j, γ, γ' ≥ 0; polygon:
// δ = 0; nothing: δ·f_m ≤ 0 for every vertex), and g = (g_1, g_2, g_3) must lie in the 6-D range of
// S = [A_1ᵀ; A_2ᵀ; A_3ᵀ], three linear conditions C g = 0. The face types whose unknowns number three are
// edge-edge-edge (k³), polygon-edge-vertex (6 k²) and polygon-polygon-nothing (3): each a 3 × 4 homogeneous
// system solved by cofactors, its sign fixed by the cone conditions, u = S⁺g. Every accepted candidate is a
// supporting hyperplane (checked against all 3k wrenches before it counts), so the minimum distance is an
// upper bound of Q1 always and equals it since the enumeration holds every facet.

#include <optional>

#include "tipgrasp/grasping/grasp_quality.hpp"

namespace tipgrasp::grasping::detail {

/// Q1 of the 6 × 3k wrenches W laid out as contactWrenches lays out three contacts (contact i's k edges in
/// columns ik..ik+k−1, in order around its pyramid). nullopt when W does not have that structure (not three
/// convex planar polygons, k > 16, μ = 0): the caller then uses the general hull. Wrenches that lie in one
/// hyperplane (identical or collinear contacts, or three contacts sharing one normal) are not force closure.
std::optional<GraspQuality> threePolygonQ1(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, int k);

}  // namespace tipgrasp::grasping::detail
