// The one place where scat::Status becomes grpc::Status (the codes are spelled alike, so
// the conversion is a cast; the message travels unchanged). UNAUTHENTICATED, which the core
// never produces, is made at the RPC boundary only (rpc/depth_service.cc).
#pragma once

#include <grpcpp/support/status.h>

#include "core/util/status.h"

namespace scat::serve {

grpc::Status ToGrpcStatus(const Status& s);

// "OK", "INVALID_ARGUMENT", ..., "UNAUTHENTICATED".
const char* GrpcCodeName(grpc::StatusCode code);

}  // namespace scat::serve
