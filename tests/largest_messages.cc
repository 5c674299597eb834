// ik.v1 messages at their largest; see largest_messages.h.
#include "tests/largest_messages.h"

#include <string>

#include "google/protobuf/descriptor.h"
#include "ik/v1/ik.pb.h"

namespace ik::testing {

using google::protobuf::FieldDescriptor;

void FillLargest(google::protobuf::Message* message, std::size_t targets) {
  const google::protobuf::Descriptor* descriptor = message->GetDescriptor();
  const google::protobuf::Reflection* reflection = message->GetReflection();
  for (int f = 0; f < descriptor->field_count(); ++f) {
    const FieldDescriptor* field = descriptor->field(f);
    reflection->ClearField(message, field);
    if (!field->is_repeated()) {
      switch (field->cpp_type()) {
        case FieldDescriptor::CPPTYPE_DOUBLE:
          reflection->SetDouble(message, field, kLongestDouble);
          break;
        case FieldDescriptor::CPPTYPE_BOOL:
          reflection->SetBool(message, field, true);
          break;
        case FieldDescriptor::CPPTYPE_ENUM:
          reflection->SetEnumValue(message, field, -1);
          break;
        case FieldDescriptor::CPPTYPE_MESSAGE:
          FillLargest(reflection->MutableMessage(message, field), targets);
          break;
        default:  // ik.v1 has no other singular field types
          break;
      }
      continue;
    }
    if (field->enum_type() == v1::BatchAnswerField_descriptor()) {
      for (int v = 0; v < field->enum_type()->value_count(); ++v) {
        const int value = field->enum_type()->value(v)->number();
        if (value == v1::BATCH_ANSWER_FIELD_UNSPECIFIED) continue;
        reflection->AddEnumValue(message, field, value);
      }
      continue;
    }
    for (std::size_t i = 0; i < targets; ++i) {
      switch (field->cpp_type()) {
        case FieldDescriptor::CPPTYPE_DOUBLE:
          reflection->AddDouble(message, field, kLongestDouble);
          break;
        case FieldDescriptor::CPPTYPE_ENUM: {
          const google::protobuf::EnumDescriptor* type = field->enum_type();
          int largest = type->value(0)->number();
          for (int v = 1; v < type->value_count(); ++v) {
            largest = std::max(largest, type->value(v)->number());
          }
          reflection->AddEnumValue(message, field, largest);
          break;
        }
        case FieldDescriptor::CPPTYPE_MESSAGE:  // a chain of a batch
          FillLargest(reflection->AddMessage(message, field), targets);
          break;
        default:  // ik.v1's batch arrays are doubles, enums and messages
          break;
      }
    }
  }
}

std::unique_ptr<google::protobuf::Message> LargestMessage(
    std::string_view full_name, std::size_t targets) {
  const google::protobuf::Descriptor* descriptor =
      google::protobuf::DescriptorPool::generated_pool()->FindMessageTypeByName(
          std::string(full_name));
  if (descriptor == nullptr) return nullptr;
  std::unique_ptr<google::protobuf::Message> message(
      google::protobuf::MessageFactory::generated_factory()
          ->GetPrototype(descriptor)
          ->New());
  FillLargest(message.get(), targets);
  return message;
}

}  // namespace ik::testing
