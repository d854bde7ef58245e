// The one place where scat::Status becomes grpc::Status (the codes are spelled alike, so
// the conversion is a cast; the message travels unchanged).
#pragma once

#include <grpcpp/support/status.h>

#include "core/util/status.h"

namespace scat::serve {

grpc::Status ToGrpcStatus(const Status& s);

}  // namespace scat::serve
