// Which arrays of a batch answer (ik.v1 SolveBatchResponse,
// Solve3BatchResponse) a request's answer_fields ask for: one reading of
// BatchAnswerField for the service, the shadow verifier and the clients.
#ifndef IK_PROTO_BATCH_ANSWER_FIELDS_H_
#define IK_PROTO_BATCH_ANSWER_FIELDS_H_

#include "google/protobuf/repeated_field.h"
#include "ik/v1/ik.pb.h"

namespace ik {

// The arrays asked for; outcome is always part of the answer. stretch_factor
// and soften_distance are further limited (by the service) to requests that
// enable stretch or soften.
struct BatchAnswerSelection {
  bool angles = true;  // planar shoulder_angle, elbow_angle; 3D elbow_angle
  bool end = true;     // end_x, end_y (, end_z)
  bool elbow = true;   // 3D elbow_x, elbow_y, elbow_z
  bool miss_distance = true;
  bool stretch_factor = true;
  bool soften_distance = true;

  // Everything a pose and its miss distance need (what a verifier checks).
  bool HasPose() const { return angles && end && miss_distance; }
};

// The selection of answer_fields: empty = every array, otherwise the arrays
// named (OUTCOME names none besides the outcome; repeats count once; values
// that name no array are ignored here and refused by request validation).
inline BatchAnswerSelection SelectBatchAnswer(
    const google::protobuf::RepeatedField<int>& answer_fields) {
  if (answer_fields.empty()) return BatchAnswerSelection{};
  BatchAnswerSelection s{.angles = false,
                         .end = false,
                         .elbow = false,
                         .miss_distance = false,
                         .stretch_factor = false,
                         .soften_distance = false};
  for (const int field : answer_fields) {
    s.angles |= field == v1::BATCH_ANSWER_FIELD_ANGLES;
    s.end |= field == v1::BATCH_ANSWER_FIELD_END;
    s.elbow |= field == v1::BATCH_ANSWER_FIELD_ELBOW;
    s.miss_distance |= field == v1::BATCH_ANSWER_FIELD_MISS_DISTANCE;
    s.stretch_factor |= field == v1::BATCH_ANSWER_FIELD_STRETCH_FACTOR;
    s.soften_distance |= field == v1::BATCH_ANSWER_FIELD_SOFTEN_DISTANCE;
  }
  return s;
}

}  // namespace ik

#endif  // IK_PROTO_BATCH_ANSWER_FIELDS_H_
