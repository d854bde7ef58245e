"""Python client of scat-serve (scatdepth.v1.DepthService).

Uses Debian's python3-grpcio / python3-protobuf and the stubs that the CMake build
generates into <build>/python (proto/CMakeLists.txt). Those are found through
$SCAT_PYTHON_STUBS, else <repo>/build/python or <repo>/build-serve/python.
"""
import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
_REPO = os.path.normpath(os.path.join(_HERE, "..", "..", ".."))


def _add_stub_path():
    candidates = [os.environ.get("SCAT_PYTHON_STUBS", "")]
    candidates += [os.path.join(_REPO, d, "python") for d in ("build", "build-serve")]
    for c in candidates:
        if c and os.path.isfile(os.path.join(c, "scatdepth", "v1", "depth_service_pb2.py")):
            if c not in sys.path:
                sys.path.insert(0, c)
            return
    raise ImportError("scatdepth stubs not found: build the project (target scat_proto_python) "
                      "or set SCAT_PYTHON_STUBS to <build>/python")


try:
    from scatdepth.v1 import depth_service_pb2  # noqa: F401
except ImportError:
    _add_stub_path()

from scatdepth_client.client import DepthClient, RpcFailure  # noqa: E402,F401
