"""A short example: depth for one image from a running scat-serve.

    PYTHONPATH=clients/python /usr/bin/python3 clients/python/example.py IMAGE [HOST:PORT]
"""
import sys

import numpy as np

import scatdepth_client

image_path = sys.argv[1]
server = sys.argv[2] if len(sys.argv) > 2 else "127.0.0.1:50051"
client = scatdepth_client.DepthClient(server)
print("ready:", client.ready())
with open(image_path, "rb") as f:
    resp = client.estimate(f.read(), output_format="float32")
depth = np.frombuffer(resp.depth, dtype="<f4").reshape(resp.height, resp.width)
print(f"{resp.model.model_id} {resp.model.version}: depth {depth.shape}, median {np.median(depth):.3f}, "
      f"server {1000 * resp.timings.total_seconds:.1f} ms (inference {1000 * resp.timings.inference_seconds:.1f} ms)")
