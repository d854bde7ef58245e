"""python3 -m scatdepth_client {estimate,stress,health} --server HOST:PORT ...

  estimate --input IMG_OR_DIR --output DIR [--format png16|npy|color]
  stress   --input IMG [--corruptions fog,snow|all] [--severities 1,3] [--ground-truth GT.png]
  health   exit 0 only when the server is ready
  probe    the latest live robustness probe (mRR, mCE, RR per corruption)

TLS: --tls-ca CA.pem (the server's CA), plus --tls-cert C.pem --tls-key K.pem for mutual TLS.
Errors print the gRPC status name and message and exit 1.
"""
import argparse
import os
import sys

import scatdepth_client
from scatdepth_client.client import RpcFailure

IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".ppm")


def _images(path):
    if os.path.isdir(path):
        return sorted(os.path.join(path, f) for f in os.listdir(path) if f.lower().endswith(IMAGE_EXTENSIONS))
    return [path]


def _estimate(client, args):
    os.makedirs(args.output, exist_ok=True)
    fmt = "float32" if args.format == "npy" else args.format
    suffix = {"png16": "_depth.png", "npy": ".npy", "color": "_color.png"}[args.format]
    for path in _images(args.input):
        with open(path, "rb") as f:
            resp = client.estimate(f.read(), output_format=fmt, request_id=os.path.basename(path))
        out = os.path.join(args.output, os.path.splitext(os.path.basename(path))[0] + suffix)
        if args.format == "npy":
            import numpy as np
            depth = np.frombuffer(resp.depth, dtype="<f4").reshape(resp.height, resp.width)
            np.save(out, depth)
        else:
            with open(out + ".tmp", "wb") as f:
                f.write(resp.depth)
            os.replace(out + ".tmp", out)
        print(f"{path} -> {out} ({resp.width}x{resp.height}, median {resp.stats.median:.3f}, "
              f"server {1000 * resp.timings.total_seconds:.1f} ms)")
    return 0


def _stress(client, args):
    with open(args.input, "rb") as f:
        image = f.read()
    gt = b""
    if args.ground_truth:
        with open(args.ground_truth, "rb") as f:
            gt = f.read()
    corruptions = [c for c in args.corruptions.split(",") if c]
    severities = [int(s) for s in args.severities.split(",") if s]

    def progress(p):
        print(f"\r[{p.done}/{p.total}] {p.last_case.corruption} {p.last_case.severity}", end="", file=sys.stderr)

    r = client.stress(image, corruptions, severities, gt, on_progress=progress)
    print(file=sys.stderr)
    _print_report(r)
    return 0


def _probe(client, args):
    p = client.probe_results()
    print(f"probe run {p.run} finished {p.finished_at} over {p.canary_frames} canary frame(s)")
    _print_report(p.report)
    return 0


def _print_report(r):
    print(f"model {r.model.model_id} ({r.model.version}), {len(r.cases)} cases in {r.total_seconds:.2f} s, "
          f"scored against the {r.reference.replace('_', ' ')}")
    print(f"{'corruption':18s} {'abs_rel':>8s} {'a1':>8s} {'DEE':>8s} {'CE':>8s} {'RR':>8s}")
    for c in r.corruptions:
        print(f"{c.corruption:18s} {c.abs_rel:8.3f} {c.a1:8.3f} {c.dee:8.3f} {100 * c.ce:8.1f} {100 * c.rr:8.1f}")
    print(f"DEE clean {r.dee_clean:.3f}   mCE {r.mce:.2f}   mRR {r.mrr:.2f}")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m scatdepth_client", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--server", default="127.0.0.1:50051")
    parser.add_argument("--timeout", type=float, default=30.0, help="seconds per call")
    parser.add_argument("--token-file", default="", help="file with the server's bearer token")
    parser.add_argument("--tls", action="store_true", help="TLS with the system's root certificates")
    parser.add_argument("--tls-ca", default="", help="PEM CA of the server's certificate (TLS on)")
    parser.add_argument("--tls-cert", default="", help="PEM client certificate (mutual TLS)")
    parser.add_argument("--tls-key", default="", help="PEM private key of --tls-cert")
    parser.add_argument("--tls-server-name", default="", help="name to check the server's certificate against")
    parser.add_argument("--lb", choices=["pick_first", "round_robin"], default="pick_first",
                        help="gRPC load balancing over the addresses --server resolves to")
    sub = parser.add_subparsers(dest="command", required=True)
    e = sub.add_parser("estimate")
    e.add_argument("--input", required=True)
    e.add_argument("--output", required=True)
    e.add_argument("--format", choices=["png16", "npy", "color"], default="png16")
    s = sub.add_parser("stress")
    s.add_argument("--input", required=True)
    s.add_argument("--ground-truth", default="")
    s.add_argument("--corruptions", default="all")
    s.add_argument("--severities", default="")
    sub.add_parser("health")
    sub.add_parser("probe")
    args = parser.parse_args(argv)
    token = ""
    if args.token_file:
        with open(args.token_file) as f:
            token = f.read().strip()
    if bool(args.tls_cert) != bool(args.tls_key):
        parser.error("--tls-cert and --tls-key go together")

    def pem(path):
        if not path:
            return None
        with open(path, "rb") as f:
            return f.read()

    client = scatdepth_client.DepthClient(args.server, timeout=args.timeout, token=token, tls=args.tls,
                                          tls_ca=pem(args.tls_ca), tls_cert=pem(args.tls_cert),
                                          tls_key=pem(args.tls_key), tls_server_name=args.tls_server_name,
                                          load_balancing=args.lb)
    try:
        if args.command == "estimate":
            return _estimate(client, args)
        if args.command == "stress":
            return _stress(client, args)
        if args.command == "probe":
            return _probe(client, args)
        ready = client.ready()
        print("ready" if ready else "not ready")
        return 0 if ready else 1
    except RpcFailure as f:
        print(f"scatdepth_client: {f}", file=sys.stderr)
        return 1
    finally:
        client.close()


if __name__ == "__main__":
    sys.exit(main())
