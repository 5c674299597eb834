// Stretch and soft IK reach functions; see reach_shaping.h.
#include "ik/reach_shaping.h"

#include <algorithm>
#include <cmath>

namespace ik {

double StretchFactor(const StretchOptions& stretch, double distance,
                     double total_length, double tolerance) {
  if (!stretch.enabled || !(distance > total_length + tolerance)) return 1.0;
  return std::min(distance / total_length, stretch.max_ratio);
}

double SoftenedDistance(double soften, double distance, double total_length) {
  if (!(soften > 0.0)) return distance;
  const double soft_length = soften * total_length;      // da
  const double soft_start = total_length - soft_length;  // ds
  if (!(distance > soft_start)) return distance;
  // expm1 keeps the curve's slope-1 start exact for d just past ds.
  const double softened =
      soft_start -
      soft_length * std::expm1(-(distance - soft_start) / soft_length);
  return std::min(softened, distance);
}

}  // namespace ik
