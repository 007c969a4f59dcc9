#!/usr/bin/env python3
"""Collects criterion results into one JSON object (milliseconds), printed and written to
target/bench-summary.json. Keys are the benchmark ids with '/' replaced by '_'. Browser
figures, when present in target/bench-browser.json, the baked file's size, when present in
target/bake-size.json (written by the `model` bench), and the GPU's figures with their adapter,
when present in target/bench-gpu.json (the `gpu` bench, `make bench-gpu`), are merged in."""
import json
import os
import pathlib
import sys

target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", "target"))
root = target / "criterion"
summary = {}
for bench in sorted(root.glob("**/new/benchmark.json")):
    meta = json.loads(bench.read_text())
    est = json.loads((bench.parent / "estimates.json").read_text())
    key = "_".join(p for p in (meta.get("group_id"), meta.get("function_id"), meta.get("value_str")) if p)
    summary[key] = round(est["mean"]["point_estimate"] / 1e6, 5)

if "douglas_step_ms_65" in summary and "explicit_sweep_ms_65" in summary:
    summary["douglas_over_explicit_65"] = round(summary["douglas_step_ms_65"] / summary["explicit_sweep_ms_65"], 3)

for extra in ("bench-browser.json", "bake-size.json", "bench-gpu.json"):
    path = target / extra
    if path.exists():
        summary.update(json.loads(path.read_text()))

# wasm against native, both 4 lanes wide (simd128; x86-64's baseline SSE2).
for key in ("douglas_step_ms_65", "douglas_step_ms_129", "explicit_sweep_ms_65"):
    if key in summary and f"wasm_{key}" in summary:
        summary[f"wasm_over_native_{key}"] = round(summary[f"wasm_{key}"] / summary[key], 3)

if not summary:
    sys.exit(f"no criterion results under {root}")
out = target / "bench-summary.json"
out.write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
print(json.dumps(summary, indent=2, sort_keys=True))
