#!/usr/bin/env python3
"""Merges the figures of one benchmark run into one JSON list and prints a table.

Inputs: Google Benchmark JSON files (--gbench, repeated) whose median aggregates are
mapped to result names here, and JSON lists of results written by luxpose-loadgen and
scripts/bench (--results, repeated). Output: a JSON list of objects with name, value,
unit and, where a baseline was measured in the same run, baseline and ratio.
"""
import argparse
import json
import re
import sys

# Google Benchmark run name -> (result name, field, unit, scale). Field is a counter or
# "real_time" (in the run's time_unit, scaled to the unit given).
SIZES = {"1000": "1k", "100000": "100k", "1000000": "1m"}
FRAMES = {"640/480": "480p", "1280/720": "720p", "1920/1080": "1080p"}


def gbench_results(path):
    with open(path) as f:
        data = json.load(f)
    out = {}
    per_unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if b.get("error_occurred"):
            raise SystemExit(f"benchmark {b['name']} failed: {b.get('error_message')}")
        name = re.sub(r"(/min_time:[0-9.]+|/real_time|_median)$", "", b["run_name"])
        name = re.sub(r"/min_time:[0-9.]+", "", name)
        seconds = b["real_time"] * per_unit[b["time_unit"]]
        out[name] = (seconds, b)
    return out


def map_gbench(runs):
    res = []

    def add(name, value, unit):
        res.append({"name": name, "value": value, "unit": unit})

    for run, (seconds, b) in runs.items():
        if run == "BM_CorrectEach":
            # What PredictBatch does: Correct on one pinned version, measurement by
            # measurement.
            add("predict_batch_per_s", b["items_per_second"], "1/s")
        elif m := re.fullmatch(r"BM_Train/(\d+)", run):
            add(f"train_{SIZES[m[1]]}_s", seconds, "s")
        elif m := re.fullmatch(r"BM_TrainPublished/(\d+)", run):
            add(f"train_published_{SIZES[m[1]]}_s", seconds, "s")
        elif m := re.fullmatch(r"BM_NaiveNormalEquations/(\d+)", run):
            add(f"naive_fit_{SIZES[m[1]]}_s", seconds, "s")
        elif m := re.fullmatch(r"BM_StoreInsertRun/(\d+)", run):
            add("store_insert_samples_per_s", b["items_per_second"], "1/s")
        elif m := re.fullmatch(r"BM_LoadTrainingSet/(\d+)", run):
            add("load_training_set_samples_per_s", b["items_per_second"], "1/s")
            add(f"load_training_set_{SIZES[m[1]]}_s", seconds, "s")
        elif m := re.fullmatch(r"BM_(Ours|ArucoBare)/(\d+/\d+)", run):
            prefix = "frame" if m[1] == "Ours" else "aruco_bare"
            size = FRAMES[m[2]]
            add(f"{prefix}_{size}_ms", seconds * 1e3, "ms")
            add(f"{prefix}_{size}_found_ratio", b["found_ratio"], "")
            add(f"{prefix}_{size}_z_mae_mm", b["z_mae_mm"], "mm")
    return res


# result -> its baseline: ratio = value / baseline.
BASELINES = {
    **{f"train_{s}_s": f"naive_fit_{s}_s" for s in SIZES.values()},
    **{f"train_published_{s}_s": f"naive_fit_{s}_s" for s in SIZES.values()},
    **{f"frame_{s}_ms": f"aruco_bare_{s}_ms" for s in FRAMES.values()},
    **{f"frame_{s}_z_mae_mm": f"aruco_bare_{s}_z_mae_mm" for s in FRAMES.values()},
    "memory_fleet_rss_mb": "memory_empty_rss_mb",
}

# Targets of the benchmark issue: (result, "ratio" or "value", op, limit).
TARGETS = [
    ("predict_unary_qps_1", "ratio", ">=", 0.9),
    ("predict_unary_qps_8", "ratio", ">=", 0.9),
    ("predict_unary_qps_64", "ratio", ">=", 0.9),
    ("predict_unary_p50_us_1", "ratio", "<=", 1.1),
    ("stream_over_unary_qps_8", "ratio", ">=", 3.0),
    ("stream_over_unary_qps_64", "ratio", ">=", 3.0),
    ("predict_batch_per_s", "value", ">=", 50e6),
    ("train_published_1m_s", "value", "<=", 0.3),
    ("ingest_samples_per_s", "value", ">=", 500e3),
    ("ingest_postgres_samples_per_s", "value", ">=", 300e3),
    ("fleet_load_p99_ms", "value", "<=", 10.0),
    ("frame_1080p_ms", "ratio", "<", 1.0),
]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gbench", action="append", default=[])
    ap.add_argument("--results", action="append", default=[])
    ap.add_argument("--out", required=True)
    ap.add_argument("--require", help="comma-separated names that must be present")
    args = ap.parse_args()

    results = []
    for path in args.gbench:
        results += map_gbench(gbench_results(path))
    for path in args.results:
        with open(path) as f:
            results += json.load(f)
    by_name = {r["name"]: r for r in results}

    # Streaming against unary Predict at the same calls in flight.
    for r in list(results):
        m = re.fullmatch(r"predict_stream_qps_(\d+)", r["name"])
        unary = by_name.get(f"predict_unary_qps_{m[1]}") if m else None
        if unary:
            derived = {"name": f"stream_over_unary_qps_{m[1]}", "value": r["value"],
                       "unit": "1/s", "baseline": unary["value"]}
            results.append(derived)
            by_name[derived["name"]] = derived
    for name, base in BASELINES.items():
        if name in by_name and base in by_name:
            by_name[name]["baseline"] = by_name[base]["value"]
    for r in results:
        if "baseline" in r:
            r["ratio"] = r["value"] / r["baseline"] if r["baseline"] else None

    with open(args.out, "w") as f:
        json.dump(results, f, indent=2)
        f.write("\n")

    verdict = {}
    for name, field, op, limit in TARGETS:
        r = by_name.get(name)
        if not r or r.get(field) is None:
            continue
        v = r[field]
        ok = {"<": v < limit, "<=": v <= limit, ">=": v >= limit}[op]
        verdict[name] = f"{'met' if ok else 'MISSED'} ({field} {op} {limit:g})"

    def fmt(v):
        if v is None:
            return ""
        if abs(v) >= 1e6:
            return f"{v / 1e6:.2f}M"
        if abs(v) >= 1e4:
            return f"{v / 1e3:.1f}k"
        return f"{v:.4g}"

    print(f"{'result':34} {'value':>10} {'unit':5} {'baseline':>10} {'ratio':>7}  target")
    for r in results:
        print(f"{r['name']:34} {fmt(r['value']):>10} {r['unit']:5} "
              f"{fmt(r.get('baseline')):>10} {fmt(r.get('ratio')):>7}  "
              f"{verdict.get(r['name'], '')}")
    print(f"\n{len(results)} results written to {args.out}")

    if args.require:
        missing = [n for n in args.require.split(",") if n not in by_name]
        if missing:
            print("missing results: " + ", ".join(missing), file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
