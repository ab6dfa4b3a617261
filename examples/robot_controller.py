#!/usr/bin/python3
"""A robot controller's loop: stream the tracker's measurements to luxpose at 30 Hz and
move to each corrected position; hold position on a refusal.

The measurements are the bundled rail run's (data/acteck_cw760.csv), with every tenth
taken in light the model was never trained on (2000 lux), so that refusals happen.
Needs a server with the camera trained (scripts/demo, or luxposectl upload and train).

  PYTHONPATH=build/python examples/robot_controller.py --server 127.0.0.1:50051 \
      --camera acteck-cw760
"""

import argparse
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
try:
    import luxpose
except ImportError:  # run from a built checkout
    sys.path.insert(0, os.path.join(HERE, "..", "build", "python"))
    import luxpose


def measurements(path, hz, sent):
    """The run's measured poses, paced at hz; sent[i] is when the i-th went out."""
    start = time.monotonic()
    for i, row in enumerate(luxpose.read_run_csv(path)):
        time.sleep(max(0.0, start + i / hz - time.monotonic()))
        sent.append(time.monotonic())
        yield dict(row, lux=2000.0) if i % 10 == 9 else row


def percentile(values, q):
    """The nearest-rank q-quantile (nan for none)."""
    ranked = sorted(values)
    return ranked[max(0, math.ceil(q * len(ranked)) - 1)] if ranked else math.nan


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--server", default=os.environ.get("LUXPOSE_SERVER", "127.0.0.1:50051"))
    ap.add_argument("--camera", default="acteck-cw760")
    ap.add_argument("--token", default=os.environ.get("LUXPOSE_TOKEN"))
    ap.add_argument("--csv", default=os.path.join(HERE, "..", "data", "acteck_cw760.csv"))
    ap.add_argument("--hz", type=float, default=30.0)
    args = ap.parse_args()

    sent, latencies, refused, target = [], [], 0, None
    with luxpose.Client(args.server, token=args.token) as client:
        try:
            for i, a in enumerate(client.predict_stream(args.camera,
                                                        measurements(args.csv, args.hz, sent))):
                latencies.append((time.monotonic() - sent[i]) * 1000)
                if isinstance(a, luxpose.Refused):  # answered in place: hold position
                    refused += 1
                    why = "light outside the trained span" \
                        if a.reason == "OUTSIDE_LUX_SPAN" else a.message[:80]
                    print(f"{i:3d} refused {a.reason}: {why}; holding at {target}")
                    continue
                if isinstance(a, luxpose.Error):  # no refusal: no camera, version, ...
                    print(f"{i:3d} failed: {a}", file=sys.stderr)
                    return 1
                target = (round(a.x_mm, 1), round(a.y_mm, 1), round(a.z_mm, 1))
                print(f"{i:3d} move to {target} mm  z in [{a.z_lo_mm:.1f}, {a.z_hi_mm:.1f}]"
                      f"  v{a.version}")
        except luxpose.Error as e:
            print(f"stream failed: {e}", file=sys.stderr)
            return 1
    print(f"answered {len(latencies) - refused}, refused {refused}; round trip "
          f"p50 {percentile(latencies, 0.50):.2f} ms, p99 {percentile(latencies, 0.99):.2f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
