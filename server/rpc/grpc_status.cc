#include "server/rpc/grpc_status.h"

namespace scat::serve {

grpc::Status ToGrpcStatus(const Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(static_cast<int>(s.code())), s.message());
}

const char* GrpcCodeName(grpc::StatusCode code) {
  if (code == grpc::StatusCode::UNAUTHENTICATED) return "UNAUTHENTICATED";
  return StatusCodeName(static_cast<StatusCode>(static_cast<int>(code)));
}

}  // namespace scat::serve
