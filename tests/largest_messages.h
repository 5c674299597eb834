// Test support: ik.v1 messages at their largest on the wire, built for real
// through reflection over ik.proto's descriptors, so that their sizes owe
// nothing to the size tables they test (server/service/message_shapes.h): a
// field added to ik.proto is filled here without a change.
#ifndef IK_TESTS_LARGEST_MESSAGES_H_
#define IK_TESTS_LARGEST_MESSAGES_H_

#include <cstddef>
#include <memory>
#include <string_view>

#include "google/protobuf/message.h"

namespace ik::testing {

// The longest double in shortest round-trip text (24 characters); on the
// wire every double is 8 bytes.
inline constexpr double kLongestDouble = -2.2250738585072014e-308;

// Sets every field of `message`, nested messages included, to its largest:
// doubles kLongestDouble, bools true, singular enums -1 (a 10-byte varint),
// a repeated BatchAnswerField every value but UNSPECIFIED once, and every
// other repeated field `targets` entries (an enum's its largest value, a
// message's entries each filled so, as the chains of a SolveJointsBatch).
// Such a message need not be valid; it is the bound a valid one stays under.
void FillLargest(google::protobuf::Message* message, std::size_t targets);

// A new message of the generated type `full_name` ("ik.v1.SolveBatchRequest"),
// filled by FillLargest; null when no such type is linked in.
std::unique_ptr<google::protobuf::Message> LargestMessage(
    std::string_view full_name, std::size_t targets);

}  // namespace ik::testing

#endif  // IK_TESTS_LARGEST_MESSAGES_H_
