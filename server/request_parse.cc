#include "server/request_parse.h"

#include <cstring>
#include <mutex>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "google/protobuf/stubs/logging.h"
#include "grpc/byte_buffer.h"
#include "grpc/byte_buffer_reader.h"
#include "grpc/slice.h"

namespace mspddp::server {
namespace {

namespace pb = ::mspddp::planner::v1;

// What protobuf logs while this thread parses a request (its only message then is a string
// field's bad UTF-8): kept to name the field, not written to stderr.
thread_local std::string* t_parse_log = nullptr;
thread_local const char* t_unparsed = nullptr;
google::protobuf::LogHandler* g_protobuf_log = nullptr;  // the handler before ours

void CapturingLogHandler(google::protobuf::LogLevel level, const char* file, int line,
                         const std::string& message) {
  if (t_parse_log != nullptr) {
    if (t_parse_log->empty()) *t_parse_log = message;
    return;
  }
  if (g_protobuf_log != nullptr) g_protobuf_log(level, file, line, message);
}

// protobuf's "String field 'mspddp.planner.v1.Waypoint.name' contains invalid UTF-8 data when
// parsing a protocol buffer. ...": the field, by its message and name.
std::string Utf8Field(const std::string& log) {
  const std::string kStart = "String field '";
  const size_t start = log.find(kStart);
  if (start == std::string::npos) return "";
  const size_t name = start + kStart.size();
  const size_t end = log.find('\'', name);
  if (end == std::string::npos) return "";
  absl::string_view field(log.data() + name, end - name);
  absl::ConsumePrefix(&field, "mspddp.planner.v1.");
  return std::string(field);
}

}  // namespace

absl::Status ParsePlanRequest(absl::string_view bytes, pb::PlanRequest* request) {
  static std::once_flag installed;
  std::call_once(installed,
                 [] { g_protobuf_log = google::protobuf::SetLogHandler(CapturingLogHandler); });
  std::string log;
  t_parse_log = &log;
  const bool parsed = request->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()));
  t_parse_log = nullptr;
  if (parsed) return absl::OkStatus();
  request->Clear();
  if (const std::string field = Utf8Field(log); !field.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, " is not valid UTF-8: a string field must be (send raw bytes base64-encoded)"));
  }
  return absl::InvalidArgumentError(
      "the request's bytes are not a PlanRequest message (they do not parse as its protobuf "
      "encoding): send a mspddp.planner.v1.PlanRequest serialised");
}

const char* UnparsedRequestReason() { return t_unparsed; }

PlanRequestHandler::PlanRequestHandler(GetReactor get_reactor) : handler_(std::move(get_reactor)) {}

// The call's reason travels as its handler data, from Deserialize to here; gRPC's handler makes
// the reactor within RunHandler, on this thread.
void PlanRequestHandler::RunHandler(const HandlerParameter& param) {
  t_unparsed = static_cast<const char*>(param.internal_data);
  handler_.RunHandler(param);
  t_unparsed = nullptr;
}

// As gRPC's own Deserialize (which owns and frees `request`), but bytes that do not parse still
// make a request (empty), with the status OK: gRPC's handler would otherwise answer UNIMPLEMENTED.
// The bytes are copied out of gRPC's slices once (at most --max_request_bytes).
void* PlanRequestHandler::Deserialize(grpc_call* call, grpc_byte_buffer* request,
                                      grpc::Status* status, void** handler_data) {
  auto* parsed =
      new (grpc::g_core_codegen_interface->grpc_call_arena_alloc(call, sizeof(Request))) Request();
  absl::Status outcome = absl::InvalidArgumentError("the call carried no request message");
  grpc_byte_buffer_reader reader;
  if (request != nullptr && grpc_byte_buffer_reader_init(&reader, request) != 0) {
    const grpc_slice bytes = grpc_byte_buffer_reader_readall(&reader);
    grpc_byte_buffer_reader_destroy(&reader);
    outcome = ParsePlanRequest(
        absl::string_view(reinterpret_cast<const char*>(GRPC_SLICE_START_PTR(bytes)),
                          GRPC_SLICE_LENGTH(bytes)),
        parsed);
    grpc_slice_unref(bytes);
  }
  if (request != nullptr) grpc_byte_buffer_destroy(request);
  *status = grpc::Status::OK;
  *handler_data = nullptr;
  if (!outcome.ok()) {
    // On the call's arena, freed with it: the arena runs no destructors, so plain chars.
    const std::string reason(outcome.message());
    char* text = static_cast<char*>(
        grpc::g_core_codegen_interface->grpc_call_arena_alloc(call, reason.size() + 1));
    std::memcpy(text, reason.c_str(), reason.size() + 1);
    *handler_data = text;
  }
  return parsed;
}

}  // namespace mspddp::server
