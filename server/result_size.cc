#include "server/result_size.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "mspddp/planner/v1/planner.pb.h"

namespace mspddp::server {
namespace {

namespace pb = ::mspddp::planner::v1;
using google::protobuf::FieldDescriptor;

// The longest message text the server writes (it names a waypoint or a zone and a place).
constexpr int kMaxMessageBytes = 4096;

// Sets every singular field of `message` (nested ones too) to a value of its widest encoding;
// repeated fields and strings are left to the caller.
void FillEveryField(google::protobuf::Message* message) {
  const google::protobuf::Descriptor* descriptor = message->GetDescriptor();
  const google::protobuf::Reflection* reflection = message->GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const FieldDescriptor* field = descriptor->field(i);
    if (field->is_repeated()) continue;
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
        reflection->SetDouble(message, field, 1.5);
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        reflection->SetFloat(message, field, 1.5f);
        break;
      case FieldDescriptor::CPPTYPE_BOOL:
        reflection->SetBool(message, field, true);
        break;
      case FieldDescriptor::CPPTYPE_INT32:
        reflection->SetInt32(message, field, -1);
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        reflection->SetInt64(message, field, -1);
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        reflection->SetUInt32(message, field, std::numeric_limits<uint32_t>::max());
        break;
      case FieldDescriptor::CPPTYPE_UINT64:
        reflection->SetUInt64(message, field, std::numeric_limits<uint64_t>::max());
        break;
      case FieldDescriptor::CPPTYPE_ENUM:
        reflection->SetEnumValue(message, field, -1);
        break;
      case FieldDescriptor::CPPTYPE_MESSAGE:
        FillEveryField(reflection->MutableMessage(message, field));
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        break;
    }
  }
}

template <typename Message>
Message Filled() {
  Message message;
  FillEveryField(&message);
  return message;
}

// A repeated element's size in its parent: its bytes, its tag (1 byte: fields below 16) and its
// length (a varint of its size).
int64_t ElementBytes(int64_t bytes) {
  int64_t length_bytes = 1;
  for (int64_t rest = bytes >> 7; rest > 0; rest >>= 7) ++length_bytes;
  return 1 + length_bytes + bytes;
}

}  // namespace

ResultSizeBound BoundResultSize(const RequestLimits& limits) {
  ResultSizeBound bound;
  bound.point_bytes = ElementBytes(Filled<pb::TrajectoryPoint>().ByteSizeLong());
  bound.segment_bytes = ElementBytes(Filled<pb::Segment>().ByteSizeLong()) +
                        ElementBytes(Filled<pb::WaypointResult>().ByteSizeLong());
  pb::PlanResult rest = Filled<pb::PlanResult>();
  rest.set_message(std::string(kMaxMessageBytes, 'm'));
  rest.set_request_id(std::string(std::max(0, limits.max_request_id_chars), 'r'));
  for (int i = 0; i < kMaxZones; ++i) *rest.add_zone_results() = Filled<pb::ZoneResult>();
  // The PlanEvent around it: a tag and a length of at most 5 bytes (a 32-bit size).
  bound.fixed_bytes = static_cast<int64_t>(rest.ByteSizeLong()) + 6;
  // Packed doubles: 8 bytes each, in a field whose tag and length (at most 5 bytes) the segment
  // adds; the WarmStart's own tag and length (at most 6) go with the fixed bytes.
  bound.warm_start_step_bytes = 8;
  bound.warm_start_segment_bytes = ElementBytes(Filled<pb::WarmStartSegment>().ByteSizeLong() + 6);
  bound.fixed_bytes += 6;
  return bound;
}

int64_t MaxResultBytes(const RequestLimits& limits) {
  const ResultSizeBound bound = BoundResultSize(limits);
  const int64_t segments = static_cast<int64_t>(limits.max_waypoints) + 1;
  const int64_t points = static_cast<int64_t>(limits.max_total_steps) + segments + 1;
  return bound.fixed_bytes + segments * (bound.segment_bytes + bound.warm_start_segment_bytes) +
         points * bound.point_bytes +
         static_cast<int64_t>(limits.max_total_steps) * bound.warm_start_step_bytes;
}

int64_t TrajectoryPointsWithin(const RequestLimits& limits, int64_t receive_bytes) {
  const ResultSizeBound bound = BoundResultSize(limits);
  const int64_t segments = static_cast<int64_t>(limits.max_waypoints) + 1;
  const int64_t room = receive_bytes - bound.fixed_bytes - segments * bound.segment_bytes;
  return std::max<int64_t>(0, room / bound.point_bytes);
}

}  // namespace mspddp::server
