"""Fuzz `rlcli validate` and `rlcli solve` with mutated shipped specs; not a test.

    python benchmarks/fuzz.py --cases 10000 --seed 0

Case i is made from ``random.Random(f"{seed}:{i}")``, so ``--first I --cases 1`` replays it.
``--sweep`` runs the systematic cases instead (``fuzzing.sweep``: each node of each spec
replaced by each special value, each key deleted).
The mutation engine, the worker and the rules for what is allowed are in ``tests/fuzzing.py``
(shared with ``tests/test_fuzz.py``). Prints the count of each outcome per command and every
finding; ``--save FILE`` also writes the findings as JSON lines (spec, mutations, file content).
"""

from __future__ import annotations

import argparse
import random
import re
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import fuzzing


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--first", type=int, default=0, help="Index of the first case.")
    parser.add_argument("--timeout", type=float, default=10.0, help="Seconds per command.")
    parser.add_argument("--save", type=Path, help="Write the findings here as JSON lines.")
    parser.add_argument("--progress", type=int, default=500, help="Report every N cases.")
    parser.add_argument("--sweep", action="store_true",
                        help="Instead: every node of every spec replaced by each special value.")
    args = parser.parse_args()
    if args.sweep:
        swept = list(fuzzing.sweep())
        args.first, args.cases = 0, len(swept)

    counts: Counter[str] = Counter()
    failures: Counter[str] = Counter()
    findings: list[tuple[int, fuzzing.Verdict]] = []
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as workdir:
        worker = fuzzing.Worker(workdir, timeout=args.timeout)
        try:
            for i in range(args.first, args.first + args.cases):
                case = (swept[i] if args.sweep
                        else fuzzing.mutate(random.Random(f"{args.seed}:{i}")))
                verdict = fuzzing.check(worker, case)
                counts.update(verdict.outcomes)
                for run in verdict.runs:  # what the deliberate failures (exit 1) said
                    if run.exit_code == 1 and run.stderr.strip():
                        line = run.stderr.strip().splitlines()[-1]
                        failures[re.sub(r"\d[\d.e+-]*", "#", line)[:90]] += 1
                if verdict.findings:
                    findings.append((i, verdict))
                    print(f"case {i}: {verdict.describe()}\n", flush=True)
                done = i - args.first + 1
                if args.progress and done % args.progress == 0:
                    print(f"... {done} cases, {len(findings)} with findings, "
                          f"{time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
        finally:
            worker.stop()
    elapsed = time.perf_counter() - start

    what = "sweep" if args.sweep else f"seed {args.seed}, first {args.first}"
    print(f"{args.cases} cases ({what}) in {elapsed:.0f} s "
          f"({1000 * elapsed / max(args.cases, 1):.0f} ms per case), "
          f"{worker.restarts} worker restarts")
    for command in ("validate", "solve"):
        print(f"  {command}:")
        for label, n in sorted(counts.items()):
            if label.startswith(command):
                print(f"    {label[len(command) + 1:]:40s} {n:6d}")
    print("  exit 1 messages (numbers as #):")
    for line, n in failures.most_common(12):
        print(f"    {n:5d}  {line}")
    print(f"  cases with findings: {len(findings)}")
    kinds = Counter(finding_kind(f) for _, v in findings for f in v.findings)
    for kind, n in kinds.most_common():
        print(f"    {n:5d}  {kind}")
    if args.save is not None:
        with args.save.open("w", encoding="utf-8") as f:
            for i, verdict in findings:
                f.write(f'{{"case": {i}, "verdict": {fuzzing.to_json(verdict)}}}\n')
    return 1 if findings else 0


def finding_kind(finding: str) -> str:
    """A finding cut to its kind for counting: ``command: the first 60 characters``; a finding
    without a ``command:`` prefix is its own first 60 characters."""
    command, sep, rest = finding.partition(":")
    return f"{command}:{rest[:60]}" if sep else finding[:60]


if __name__ == "__main__":
    sys.exit(main())
