// The built-in catalogues of named edge cases that every ik-verify run checks
// (unless --no-catalogue).
#ifndef IK_VERIFY_SUITE_CATALOGUE_H_
#define IK_VERIFY_SUITE_CATALOGUE_H_

#include <vector>

#include "verify_suite/named_case.h"

namespace ik::verify {

// The named edge cases every run checks (see catalogue.cc for the list): the
// classic 104/185/225 triangle, exactly stretched and folded targets, targets
// one tolerance and one ulp either side of every boundary, far beyond, too
// close, at the root, equal and very unequal bones, tiny and huge limbs near
// and far from the origin, every quadrant and -0.0 coordinates.
std::vector<NamedCase> Catalogue();

// The named edge cases of joint limits, stretch and soften: limits
// that exclude both bends, allow only the mirror, touch the solution exactly
// (elbow and shoulder), with the target at the root, too far and too close
// with the closest pose excluded, a single-pose box, a shoulder bound at -pi;
// stretch within, at exactly and beyond max_ratio, not needed, ratio 1,
// disabled; soften near and at full extension, soften = 1 (also at the root
// and into the hole), inactive below ds, too far. Not part of Catalogue():
// they need a solver that implements the features.
std::vector<NamedCase> ReachShapingCatalogue();

// The spatial edge cases: reached, too far, too close, exactly stretched and
// folded, target at the root, the pole on the line (ahead and behind), at the
// root, at the target, at the root with the target, just off the line, a far
// root, stretch within / at exactly / beyond max_ratio, soften; elbow limits
// that allow the pose, bind at max, at min, too far, too close and at the
// root, a single allowed bend, a target reached exactly at min and at max,
// and one within the tolerance of a limit (REACHED).
std::vector<NamedCase3> Catalogue3();

// The joint-frame (SolveJoints) edge cases: reached, straight (too far),
// folded (too close), exactly stretched, target at the root, the pole on the
// line, a skewed hinge, mirrored and non-uniformly scaled parents, a rotated
// and scaled elbow frame, weight 0, 0.5 and 1, twist, limits binding (too
// far, reached, too close), end rotation at full and partial weight, soften.
std::vector<NamedJointsCase> JointsCatalogue();

}  // namespace ik::verify

#endif  // IK_VERIFY_SUITE_CATALOGUE_H_
