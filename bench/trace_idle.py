#!/usr/bin/env python3
"""Where the device waits, from a hierarchical_benchmark --trace file.

Per case: how long the device was busy within the span of the solve's commands, the idle time
right after the rounds' reads of counts (the commands behind a read were often submitted long
before it ended), and the idle gaps grouped by the command that ends them, largest first.
Times are the device's profiling clock, in microseconds in the file.

Usage: bench/trace_idle.py TRACE.json [GROUPS]
"""
import collections
import json
import statistics
import sys


def report(case, commands, groups):
    # Each command: name, queued, submitted, start, end.
    commands = sorted(commands, key=lambda c: c[3])
    busy = sum(c[4] - c[3] for c in commands)
    span = commands[-1][4] - commands[0][3]
    print(f"{case}: {len(commands)} commands, device busy {busy / 1e3:.3f} ms "
          f"of a {span / 1e3:.3f} ms span")
    idle_before = collections.defaultdict(list)
    after_reads = []
    for done, following in zip(commands, commands[1:]):
        gap = following[3] - done[4]
        if gap > 0:
            idle_before[following[0]].append(gap)
        if done[0].startswith("read"):
            after_reads.append(max(gap, 0.0))
    if after_reads:
        print(f"  after {len(after_reads)} reads: idle {sum(after_reads) / 1e3:.3f} ms, "
              f"median {statistics.median(after_reads):.1f} us")
    ranked = sorted(idle_before.items(), key=lambda item: -sum(item[1]))
    for name, gaps in ranked[:groups]:
        print(f"  idle before {name:<26} {len(gaps):4d} gaps, {sum(gaps) / 1e3:.3f} ms, "
              f"median {statistics.median(gaps):.1f} us")


def main(args):
    if not args:
        sys.exit(__doc__.strip().splitlines()[-1])
    groups = int(args[1]) if len(args) > 1 else 8
    with open(args[0]) as f:
        traces = json.load(f)
    for case, trace in traces.items():
        if trace.get("device"):
            report(case, trace["device"], groups)


if __name__ == "__main__":
    main(sys.argv[1:])
