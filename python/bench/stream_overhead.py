"""Python overhead per frame: the same frames through `Stream.push` from a Python loop, and
through the Rust stream in one native call (`Model._time_rust_stream`, timed inside Rust),
alternating, in the same process. Prints per-frame times and the ratio (target: under 5 %).

    python/.venv/bin/python python/bench/stream_overhead.py [DATA] [FRAMES] [ROUNDS]
"""

import statistics
import sys
import time
from pathlib import Path

import placekit

data = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parents[2].parent / "shared" / "data")
n = int(sys.argv[2]) if len(sys.argv) > 2 else 200
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 7
classes = ["bedroom", "bathroom", "kitchen", "living_room", "dining_room"]
model = placekit.train(data / "rooms6", classes=classes)
files = sorted((data / "rooms6" / "test").rglob("*.jpg"))[:n]
frames = [placekit.read_image(f) for f in files]
py_times, rust_times = [], []
for _ in range(rounds):
    s = model.stream()
    t = time.perf_counter()
    py_names = [s.push(f)["filtered"] for f in frames]
    py_times.append(time.perf_counter() - t)
    rust, rust_names = model._time_rust_stream(frames)
    rust_times.append(rust)
    assert py_names == rust_names
py, rust = statistics.median(py_times), statistics.median(rust_times)
print(f"{len(frames)} frames ({frames[0].shape}), {rounds} rounds, medians:")
print(f"  Rust stream      {1e3 * rust / len(frames):.3f} ms/frame")
print(f"  Python Stream    {1e3 * py / len(frames):.3f} ms/frame")
print(f"  overhead         {100 * (py / rust - 1):+.2f} %  (per-round ratios: {', '.join(f'{p / r:.3f}' for p, r in zip(py_times, rust_times))})")
