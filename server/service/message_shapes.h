// The shapes of ikd's batch messages, one table per batch method: the arrays
// with one entry per target (or per chain, for SolveJointsBatch) in its
// request and its answer, the largest size of every other field, and the flag
// that caps its entries (BindingCapOf). The gRPC receive and send limits
// (server_limits.h), the memory guard's bound, the HTTP gateway's body limits
// and the limit tests all read these tables, each shape at its own cap, so a
// new batch method or a new array changes this file only;
// message_shapes_test.cc checks the tables against ik.proto's descriptors and
// against real messages built at the limit.
//
// Sizes are of the protobuf wire format as every proto3 encoder writes it:
// repeated scalars packed (tag, length varint, entries), a repeated message
// one record per entry (tag, length varint, the message).
#ifndef IK_SERVER_MESSAGE_SHAPES_H_
#define IK_SERVER_MESSAGE_SHAPES_H_

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <string_view>

#include "ik/v1/ik.pb.h"

namespace ik::server {

// Bytes of the varint encoding of `value` (1 to 10).
constexpr std::size_t VarintBytes(std::size_t value) {
  std::size_t bytes = 1;
  while (value >= 0x80) {
    value >>= 7;
    ++bytes;
  }
  return bytes;
}

// Bytes of the tag of field `field_number` (wire type included).
constexpr std::size_t TagBytes(int field_number) {
  return VarintBytes(static_cast<std::size_t>(field_number) << 3);
}

// JSON (the HTTP gateway's form) holds each number as text: the longest
// shortest-round-trip double ("-2.2250738585072014e-308") is 24
// characters; with its separator and some whitespace, 32 bytes.
inline constexpr std::size_t kJsonBytesPerNumber = 32;

// How a per-target array is written on the wire.
enum class ArrayEncoding {
  // A packed repeated scalar: one tag and length for the whole array.
  kPacked,
  // A repeated message: a tag and a length varint before every entry.
  kRecords,
};

// A repeated field with one entry per target.
struct PerTargetArray {
  std::string_view name;  // the field's name in ik.proto
  int field_number;
  // Wire bytes of its largest entry's value: 8 for a double, the varint of
  // the largest value for an enum the server writes, the largest message
  // for kRecords (its tag and length not included).
  std::size_t max_entry_bytes;
  ArrayEncoding encoding = ArrayEncoding::kPacked;
  // JSON bytes of its largest entry, in a request (the gateway's body
  // limit): one number for a scalar array.
  std::size_t max_json_entry_bytes = kJsonBytesPerNumber;
};

// Wire bytes one entry adds to its array: its value, and for kRecords its
// own tag and length.
constexpr std::size_t EntryWireBytes(const PerTargetArray& array) {
  if (array.encoding == ArrayEncoding::kPacked) return array.max_entry_bytes;
  return TagBytes(array.field_number) + VarintBytes(array.max_entry_bytes) +
         array.max_entry_bytes;
}

// Bytes of the largest entry of an ik.v1.Outcome array (the server writes
// defined values only, all of them below 128).
inline constexpr std::size_t kOutcomeEntryBytes = VarintBytes(v1::Outcome_MAX);

// One batch message: its per-target arrays, and every other field at its
// largest.
struct MessageShape {
  std::string_view name;  // full name, e.g. "ik.v1.SolveBatchRequest"
  // A request's first array is the one the gRPC service counts a batch's
  // targets by on the wire, before it parses the request (ik_service.cc).
  std::span<const PerTargetArray> arrays;
  std::size_t other_fields_bytes;
};

// Largest serialized size of a message of `shape` whose arrays hold
// `targets` entries each (absent when 0, as proto3 writes them).
constexpr std::size_t MaxMessageBytes(const MessageShape& shape,
                                      std::size_t targets) {
  std::size_t bytes = shape.other_fields_bytes;
  for (const PerTargetArray& array : shape.arrays) {
    if (targets == 0) break;
    const std::size_t payload = targets * EntryWireBytes(array);
    bytes += array.encoding == ArrayEncoding::kPacked
                 ? TagBytes(array.field_number) + VarintBytes(payload) + payload
                 : payload;
  }
  return bytes;
}

// Wire bytes per target of a message of `shape`: the sum of its arrays'
// EntryWireBytes.
constexpr std::size_t BytesPerTarget(const MessageShape& shape) {
  std::size_t bytes = 0;
  for (const PerTargetArray& array : shape.arrays) {
    bytes += EntryWireBytes(array);
  }
  return bytes;
}

// A bound on MaxMessageBytes(shape, n) - n * BytesPerTarget(shape) for every
// n below 2^31: the other fields, and each packed array's tag and a length
// varint of up to 5 bytes.
constexpr std::size_t MaxFixedBytes(const MessageShape& shape) {
  std::size_t bytes = shape.other_fields_bytes;
  for (const PerTargetArray& array : shape.arrays) {
    if (array.encoding == ArrayEncoding::kPacked) {
      bytes += TagBytes(array.field_number) + 5;
    }
  }
  return bytes;
}

// Which of the server's batch flags bounds the entries of a batch method.
enum class EntryCap {
  // Targets: --max-batch.
  kMaxBatch,
  // Chains: the smaller of --max-batch and --max-chains.
  kMaxChains,
};

// The server's batch flags, as every layer that sizes or checks a batch
// takes them.
struct BatchLimits {
  std::size_t max_batch = 1'000'000;  // --max-batch
  std::size_t max_chains = 10'000;    // --max-chains
};

// The most entries a batch may hold and the flag that sets that number.
struct BindingCap {
  std::size_t entries;
  std::string_view flag;  // "--max-batch" or "--max-chains"
};

// A batch method: its request and answer, and the HTTP gateway's route.
struct BatchShape {
  std::string_view method;      // "SolveBatch", as in ik.proto's service
  std::string_view http_route;  // "/v1/solve:batch"
  MessageShape request;
  MessageShape answer;
  // What one entry of the arrays is, as messages say it ("batch of 101
  // targets exceeds ...").
  std::string_view entries = "targets";
  // The flag that caps its entries (with BindingCapOf, the number).
  EntryCap cap = EntryCap::kMaxBatch;
};

// The cap on the entries of a batch of `shape` under `limits`: --max-batch,
// or for an EntryCap::kMaxChains shape --max-chains when it is not larger.
constexpr BindingCap BindingCapOf(const BatchShape& shape,
                                  const BatchLimits& limits) {
  if (shape.cap == EntryCap::kMaxChains &&
      limits.max_chains <= limits.max_batch) {
    return {limits.max_chains, "--max-chains"};
  }
  return {limits.max_batch, "--max-batch"};
}

// Largest sizes of the fields that are not per-target arrays, as the wire
// writes them: a tag (one byte below field 16) and the value.
namespace shape_bytes {
inline constexpr std::size_t kDouble = 1 + 8;
// An enum field may hold any int32; a negative value is a 10-byte varint.
inline constexpr std::size_t kEnum = 1 + 10;
inline constexpr std::size_t kBool = 1 + 1;
// A nested message of `body` bytes (below 128, so a one-byte length).
constexpr std::size_t Nested(std::size_t body) { return 1 + 1 + body; }
inline constexpr std::size_t kVec2 = Nested(2 * kDouble);
inline constexpr std::size_t kVec3 = Nested(3 * kDouble);
inline constexpr std::size_t kLimb2 = Nested(kVec2 + 2 * kDouble);
inline constexpr std::size_t kLimb3 = Nested(kVec3 + 2 * kDouble);
inline constexpr std::size_t kJointLimits = Nested(4 * kDouble);
inline constexpr std::size_t kHingeLimits = Nested(2 * kDouble);
inline constexpr std::size_t kQuat = Nested(4 * kDouble);
inline constexpr std::size_t kFrame3 = Nested(4 * kVec3);
inline constexpr std::size_t kStretch = Nested(kBool + kDouble);
// answer_fields naming every BatchAnswerField once (repeats are allowed, and
// fit the limits' headroom).
inline constexpr std::size_t kAnswerFields =
    1 + 1 + (v1::BatchAnswerField_MAX - v1::BatchAnswerField_MIN);
}  // namespace shape_bytes

inline constexpr PerTargetArray kSolveBatchRequestArrays[] = {
    {"target_x", v1::SolveBatchRequest::kTargetXFieldNumber, 8},
    {"target_y", v1::SolveBatchRequest::kTargetYFieldNumber, 8},
};

inline constexpr PerTargetArray kSolveBatchResponseArrays[] = {
    {"outcome", v1::SolveBatchResponse::kOutcomeFieldNumber,
     kOutcomeEntryBytes},
    {"shoulder_angle", v1::SolveBatchResponse::kShoulderAngleFieldNumber, 8},
    {"elbow_angle", v1::SolveBatchResponse::kElbowAngleFieldNumber, 8},
    {"miss_distance", v1::SolveBatchResponse::kMissDistanceFieldNumber, 8},
    {"end_x", v1::SolveBatchResponse::kEndXFieldNumber, 8},
    {"end_y", v1::SolveBatchResponse::kEndYFieldNumber, 8},
    // A request has stretch or soften, never both; both are counted, so
    // the bound holds whatever combinations a later version allows.
    {"stretch_factor", v1::SolveBatchResponse::kStretchFactorFieldNumber, 8},
    {"soften_distance", v1::SolveBatchResponse::kSoftenDistanceFieldNumber, 8},
};

inline constexpr BatchShape kSolveBatchShape = {
    .method = "SolveBatch",
    .http_route = "/v1/solve:batch",
    .request = {.name = "ik.v1.SolveBatchRequest",
                .arrays = kSolveBatchRequestArrays,
                // limb, bend, tolerance, limits, stretch, soften,
                // answer_fields.
                .other_fields_bytes =
                    shape_bytes::kLimb2 + shape_bytes::kEnum +
                    shape_bytes::kDouble + shape_bytes::kJointLimits +
                    shape_bytes::kStretch + shape_bytes::kDouble +
                    shape_bytes::kAnswerFields},
    .answer = {.name = "ik.v1.SolveBatchResponse",
               .arrays = kSolveBatchResponseArrays,
               .other_fields_bytes = 0},
};

inline constexpr PerTargetArray kSolve3BatchRequestArrays[] = {
    {"target_x", v1::Solve3BatchRequest::kTargetXFieldNumber, 8},
    {"target_y", v1::Solve3BatchRequest::kTargetYFieldNumber, 8},
    {"target_z", v1::Solve3BatchRequest::kTargetZFieldNumber, 8},
    // Per-target poles are optional; the largest request has them.
    {"pole_x", v1::Solve3BatchRequest::kPoleXFieldNumber, 8},
    {"pole_y", v1::Solve3BatchRequest::kPoleYFieldNumber, 8},
    {"pole_z", v1::Solve3BatchRequest::kPoleZFieldNumber, 8},
};

inline constexpr PerTargetArray kSolve3BatchResponseArrays[] = {
    {"outcome", v1::Solve3BatchResponse::kOutcomeFieldNumber,
     kOutcomeEntryBytes},
    {"elbow_x", v1::Solve3BatchResponse::kElbowXFieldNumber, 8},
    {"elbow_y", v1::Solve3BatchResponse::kElbowYFieldNumber, 8},
    {"elbow_z", v1::Solve3BatchResponse::kElbowZFieldNumber, 8},
    {"end_x", v1::Solve3BatchResponse::kEndXFieldNumber, 8},
    {"end_y", v1::Solve3BatchResponse::kEndYFieldNumber, 8},
    {"end_z", v1::Solve3BatchResponse::kEndZFieldNumber, 8},
    {"elbow_angle", v1::Solve3BatchResponse::kElbowAngleFieldNumber, 8},
    {"miss_distance", v1::Solve3BatchResponse::kMissDistanceFieldNumber, 8},
    // As the planar answer: both counted.
    {"stretch_factor", v1::Solve3BatchResponse::kStretchFactorFieldNumber, 8},
    {"soften_distance", v1::Solve3BatchResponse::kSoftenDistanceFieldNumber, 8},
};

inline constexpr BatchShape kSolve3BatchShape = {
    .method = "Solve3Batch",
    .http_route = "/v1/solve3:batch",
    .request = {.name = "ik.v1.Solve3BatchRequest",
                .arrays = kSolve3BatchRequestArrays,
                // limb, pole, tolerance, stretch, soften, answer_fields,
                // elbow_limits.
                .other_fields_bytes =
                    shape_bytes::kLimb3 + shape_bytes::kVec3 +
                    shape_bytes::kDouble + shape_bytes::kStretch +
                    shape_bytes::kDouble + shape_bytes::kAnswerFields +
                    shape_bytes::kHingeLimits},
    .answer = {.name = "ik.v1.Solve3BatchResponse",
               .arrays = kSolve3BatchResponseArrays,
               .other_fields_bytes = 0},
};

// The largest SolveJointsRequest (every field set; soften and elbow_limits
// exclude each other, and both are counted) and SolveJointsResponse, in
// wire bytes: the body of one chain's record.
namespace shape_bytes {
// root_joint, elbow_joint, end_joint; target, pole, elbow_axis;
// twist_angle, weight, soften, tolerance, end_rotation_weight; elbow_limits;
// end_rotation.
inline constexpr std::size_t kSolveJointsRequest =
    3 * kFrame3 + 3 * kVec3 + 5 * kDouble + kHingeLimits + kQuat;
// outcome; three corrections; elbow, end; elbow_angle, miss_distance,
// soften_distance; the three frames.
inline constexpr std::size_t kSolveJointsResponse =
    kEnum + 3 * kQuat + 2 * kVec3 + 3 * kDouble + 3 * kFrame3;
}  // namespace shape_bytes

// JSON bytes of the largest SolveJointsRequest: its 56 numbers, and their
// names and braces (camelCase keys as protobuf's JSON printer writes them,
// about 400 bytes; message_shapes_test checks the sum against the real one).
inline constexpr std::size_t kSolveJointsRequestJsonBytes =
    56 * kJsonBytesPerNumber + 512;

inline constexpr PerTargetArray kSolveJointsBatchRequestArrays[] = {
    {"chains", v1::SolveJointsBatchRequest::kChainsFieldNumber,
     shape_bytes::kSolveJointsRequest, ArrayEncoding::kRecords,
     kSolveJointsRequestJsonBytes},
};

inline constexpr PerTargetArray kSolveJointsBatchResponseArrays[] = {
    {"chains", v1::SolveJointsBatchResponse::kChainsFieldNumber,
     shape_bytes::kSolveJointsResponse, ArrayEncoding::kRecords},
};

inline constexpr BatchShape kSolveJointsBatchShape = {
    .method = "SolveJointsBatch",
    .http_route = "/v1/solve_joints:batch",
    .request = {.name = "ik.v1.SolveJointsBatchRequest",
                .arrays = kSolveJointsBatchRequestArrays,
                .other_fields_bytes = 0},
    .answer = {.name = "ik.v1.SolveJointsBatchResponse",
               .arrays = kSolveJointsBatchResponseArrays,
               .other_fields_bytes = 0},
    .entries = "chains",
    .cap = EntryCap::kMaxChains,
};

// Every batch method of ik.v1.IkService.
inline constexpr std::array<const BatchShape*, 3> kBatchShapes = {
    &kSolveBatchShape, &kSolve3BatchShape, &kSolveJointsBatchShape};

// The largest MaxMessageBytes(request) (or answer) over kBatchShapes, each
// at its BindingCapOf(limits) entries.
constexpr std::size_t LargestRequestBytes(const BatchLimits& limits) {
  std::size_t bytes = 0;
  for (const BatchShape* shape : kBatchShapes) {
    bytes = std::max(
        bytes,
        MaxMessageBytes(shape->request, BindingCapOf(*shape, limits).entries));
  }
  return bytes;
}
constexpr std::size_t LargestAnswerBytes(const BatchLimits& limits) {
  std::size_t bytes = 0;
  for (const BatchShape* shape : kBatchShapes) {
    bytes = std::max(
        bytes,
        MaxMessageBytes(shape->answer, BindingCapOf(*shape, limits).entries));
  }
  return bytes;
}

// The largest BytesPerTarget(request) (or answer) over the kBatchShapes
// whose entries `cap` bounds: what the message limits grow by per entry of
// that flag (targets of --max-batch, chains of --max-chains).
constexpr std::size_t LargestRequestBytesPerEntry(EntryCap cap) {
  std::size_t bytes = 0;
  for (const BatchShape* shape : kBatchShapes) {
    if (shape->cap == cap) {
      bytes = std::max(bytes, BytesPerTarget(shape->request));
    }
  }
  return bytes;
}
constexpr std::size_t LargestAnswerBytesPerEntry(EntryCap cap) {
  std::size_t bytes = 0;
  for (const BatchShape* shape : kBatchShapes) {
    if (shape->cap == cap) {
      bytes = std::max(bytes, BytesPerTarget(shape->answer));
    }
  }
  return bytes;
}

// JSON bytes per target of a request of `shape`: the sum of its arrays'
// max_json_entry_bytes.
constexpr std::size_t JsonBytesPerTarget(const MessageShape& shape) {
  std::size_t bytes = 0;
  for (const PerTargetArray& array : shape.arrays) {
    bytes += array.max_json_entry_bytes;
  }
  return bytes;
}

}  // namespace ik::server

#endif  // IK_SERVER_MESSAGE_SHAPES_H_
