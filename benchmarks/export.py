"""Actions per second of an exported policy against rlcli's own policy call (not a test).

For each result (solved here from a shipped example at a small budget — the speed of a policy
does not depend on how well it was trained), the policy `rlcli simulate` calls
(``api.prepare(..., simulating=True)``: the controller, then the system's ``input_of``) and its
exports are timed on the same states:

  - rlcli: the controller and ``input_of`` on one state (a (1, n) batch) and on 1024;
  - python: the exported numpy module's function on one state and on 1024;
  - onnx: the exported model in onnxruntime (its CPU provider) on one state and on 1024;
  - c: the exported header's function on one state at a time, timed in C (a loop of
    ``--calls`` calls over 1024 stored states, compiled with ``cc -O2``).

Each is the median of ``--repeats`` timings; the table gives actions per second and the C
header's size. ``python benchmarks/export.py [--repeats 5] [--calls 200000]``
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

import rlcli
from rlcli import api
from rlcli.export import export

ROOT = Path(__file__).resolve().parents[1]
SPECS = ROOT / "specs"
CASES: dict[str, tuple[str, ...]] = {
    "pendulum": (),  # local_lqr: a gain
    "rotary_pendulum_balance": ("solver.algorithm=local_lqr",),  # the QUBE-Servo 2's LQR
    "pendulum_discretized": (),  # a 101×101 grid, 9 torques
    "pendulum_ppo": ("solver.steps=2048", "solver.seeds=1"),  # a [64, 64] network
}

_TIMER = """#include <stdio.h>
#include <time.h>
#include "policy.h"
int main(int argc, char **argv) {{
    static float x[1024][{n}];
    float u[{m}], sink = 0.0f;
    long calls = atol(argv[1]), k;
    int i, j;
    struct timespec a, b;
    for (i = 0; i < 1024; i++) for (j = 0; j < {n}; j++)
        if (fread(&x[i][j], sizeof(float), 1, stdin) != 1) return 1;
    clock_gettime(CLOCK_MONOTONIC, &a);
    for (k = 0; k < calls; k++) {{ policy(x[k & 1023], u); sink += u[0]; }}
    clock_gettime(CLOCK_MONOTONIC, &b);
    printf("%.9f %f\\n", (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec), sink);
    return 0;
}}
"""


def _median_rate(call: Any, count: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return count / statistics.median(times)


def _simulated(model: Any, act: Any) -> Any:
    """rlcli's own call: the controller, then the system's input (clipped, or an action)."""
    return lambda s: model.input_of(act(s))


def _rates(policy: Any, x: np.ndarray, repeats: int) -> tuple[float, float]:
    """Actions per second of ``policy`` on one state (a (1, n) batch) and on 1024."""
    one = x[:1]
    single = _median_rate(lambda: [policy(one) for _ in range(1000)], 1000, repeats)
    batch = _median_rate(lambda: [policy(x) for _ in range(20)], 20 * 1024, repeats)
    return single, batch


def _onnx(model: Any) -> Any:
    """The model in onnxruntime, one thread (as the other rows: one core's work)."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    session = ort.InferenceSession(model, options, providers=["CPUExecutionProvider"])
    return lambda s: session.run(None, {"state": s.astype(np.float32)})[0]


def _module(code: Any, folder: Path) -> Any:
    import importlib.util

    (folder / "exported.py").write_text(code, encoding="utf-8")
    spec = importlib.util.spec_from_file_location("exported", folder / "exported.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.policy


def _c_rate(code: Any, x: np.ndarray, m: int, folder: Path, calls: int, repeats: int) -> float:
    cc = shutil.which("cc")
    if cc is None:
        return float("nan")
    (folder / "policy.h").write_text(code, encoding="utf-8")
    (folder / "timer.c").write_text(
        "#include <stdlib.h>\n" + _TIMER.format(n=x.shape[1], m=m), encoding="utf-8")
    subprocess.run([cc, "-std=c99", "-O2", "-D_POSIX_C_SOURCE=199309L", "-o",
                    str(folder / "timer"), str(folder / "timer.c"), "-lm"], check=True)
    seconds = []
    for _ in range(repeats):
        out = subprocess.run([str(folder / "timer"), str(calls)], check=True,
                             input=x[:1024].astype(np.float32).tobytes(),
                             capture_output=True).stdout.split()
        seconds.append(float(out[0]))
    return calls / statistics.median(seconds)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--calls", type=int, default=200_000)
    args = parser.parse_args()
    print("| result | rlcli, 1 state | rlcli, 1024 | python, 1 | python, 1024 | onnx, 1 "
          "| onnx, 1024 | C, 1 state | C header | ONNX model |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory(prefix="rlcli-export-") as tmp:
        folder = Path(tmp)
        for name, sets in CASES.items():
            result = folder / f"{name}.json"
            result.write_text(rlcli.solve(SPECS / f"{name}.yaml", overrides=list(sets))
                              .to_json(), encoding="utf-8")
            data = yaml.safe_load((SPECS / f"{name}.yaml").read_text(encoding="utf-8"))
            prepared = api.prepare(api.load({"problem": data["problem"]}), simulating=True,
                                   policy_file=result)
            model, act = prepared.model, prepared.controller
            rng = np.random.default_rng(0)
            low = np.where(np.isfinite(model.state_low), model.state_low, -3.0)
            high = np.where(np.isfinite(model.state_high), model.state_high, 3.0)
            x = rng.uniform(low, high, (1024, model.n_states))
            own, own_batch = _rates(_simulated(model, act), x, args.repeats)
            py, py_batch = _rates(_module(export(result, "python"), folder), x, args.repeats)
            onnx_model = export(result, "onnx")
            onnx_one, onnx_batch = _rates(_onnx(onnx_model), x, args.repeats)
            code = export(result, "c")
            c = _c_rate(code, x, len(model.inputs), folder, args.calls, args.repeats)
            print(f"| {name} | {own:,.0f} | {own_batch:,.0f} | {py:,.0f} | {py_batch:,.0f} | "
                  f"{onnx_one:,.0f} | {onnx_batch:,.0f} | {c:,.0f} | "
                  f"{len(code.encode('utf-8')) / 1024:,.0f} kB | {len(onnx_model) / 1024:,.0f} kB |",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
