"""DepthClient: a thin, typed wrapper over the generated DepthService stub."""
import grpc

from scatdepth.v1 import depth_service_pb2 as pb
from scatdepth.v1 import depth_service_pb2_grpc as pb_grpc

# The server's default; gRPC's own 4 MiB is too small for depth maps.
MAX_MESSAGE_BYTES = 64 * 1024 * 1024

OUTPUT_FORMATS = {
    "float32": pb.OUTPUT_FORMAT_FLOAT32,
    "png16": pb.OUTPUT_FORMAT_PNG16,
    "color": pb.OUTPUT_FORMAT_COLOR_PNG,
}


class RpcFailure(Exception):
    """A failed call: `code` is the gRPC status name (e.g. "INVALID_ARGUMENT")."""

    def __init__(self, method, error):
        self.code = error.code().name
        self.details = error.details()
        super().__init__(f"{method} failed: {self.code}: {self.details}")


class DepthClient:
    """One channel to scat-serve. Thread-safe like the gRPC channel beneath it."""

    def __init__(self, server="127.0.0.1:50051", timeout=30.0, token="", tls=False, tls_ca=None,
                 tls_cert=None, tls_key=None, tls_server_name="", load_balancing="pick_first"):
        """tls_ca / tls_cert / tls_key are PEM bytes (CA of the server's certificate; this
        client's certificate and key for mutual TLS). Any of them, or tls=True, turns TLS on;
        tls=True alone uses the system's root certificates.

        load_balancing: gRPC's own policy over every address the target resolves to
        ("dns:///scat-serve-grpc:50051" for a headless Service, "ipv4:a:p,b:q"): "pick_first"
        (gRPC's default: one server) or "round_robin" (calls spread over every ready server,
        a stopped one routed around). ValueError for another name."""
        if load_balancing not in ("pick_first", "round_robin"):
            raise ValueError(f"load_balancing must be pick_first or round_robin, got {load_balancing!r}")
        options = [("grpc.max_receive_message_length", MAX_MESSAGE_BYTES),
                   ("grpc.max_send_message_length", MAX_MESSAGE_BYTES),
                   ("grpc.lb_policy_name", load_balancing)]
        if tls or tls_ca or tls_cert:
            if tls_server_name:
                options.append(("grpc.ssl_target_name_override", tls_server_name))
            creds = grpc.ssl_channel_credentials(root_certificates=tls_ca, private_key=tls_key,
                                                 certificate_chain=tls_cert)
            self._channel = grpc.secure_channel(server, creds, options=options)
        else:
            self._channel = grpc.insecure_channel(server, options=options)
        self._stub = pb_grpc.DepthServiceStub(self._channel)
        self.timeout = timeout
        # Sent as "authorization: Bearer <token>" when the server asks for one.
        self._metadata = (("authorization", "Bearer " + token),) if token else ()

    def close(self):
        self._channel.close()

    def _call(self, method, request):
        try:
            return getattr(self._stub, method)(request, timeout=self.timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            raise RpcFailure(method, e) from None

    def ready(self):
        return self._call("ServerReady", pb.ServerReadyRequest()).ready

    def probe_results(self):
        """The latest live robustness probe (GetProbeResultsResponse); UNAVAILABLE before one ran."""
        return self._call("GetProbeResults", pb.GetProbeResultsRequest())

    def metadata(self):
        return self._call("GetModelMetadata", pb.GetModelMetadataRequest())

    def estimate(self, encoded_image, output_format="png16", scale=0.0, request_id=""):
        """Depth for PNG/JPEG bytes. Returns the EstimateResponse."""
        req = pb.EstimateRequest(
            image=pb.Image(encoded=encoded_image),
            options=pb.EstimateOptions(output_format=OUTPUT_FORMATS[output_format], scale=scale,
                                       request_id=request_id))
        return self._call("Estimate", req)

    def stress(self, encoded_image, corruptions=(), severities=(), ground_truth_png16=b"", seed=0,
               on_progress=None):
        """Runs a stress test; calls on_progress(StressProgress) per case; returns the StressReport."""
        req = pb.StressTestRequest(image=pb.Image(encoded=encoded_image), corruptions=list(corruptions),
                                   severities=list(severities), ground_truth_png16=ground_truth_png16,
                                   seed=seed)
        report = None
        try:
            for msg in self._stub.StressTest(req, timeout=self.timeout, metadata=self._metadata):
                if msg.HasField("progress") and on_progress:
                    on_progress(msg.progress)
                if msg.HasField("report"):
                    report = msg.report
        except grpc.RpcError as e:
            raise RpcFailure("StressTest", e) from None
        if report is None:
            raise RuntimeError("StressTest ended without a report")
        return report
