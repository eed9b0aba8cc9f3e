#!/usr/bin/env python3
"""Compares two lockstep sample traces node by node.

usage: scripts/compare_lockstep_traces.py DIR_A DIR_B

DIR_A and DIR_B are IRONFLIGHT_LOCKSTEP_TRACE directories of two runs that
should be identical (docs/architecture.md, "Lockstep"). Each line of a trace is
  <node time ns> <P|D> <topic> <lockstep tag> <payload hash>
(P published, D handed to a callback). Prints, per node, "identical" or the
first sample at which the runs part; exit status 1 if any node parted.

Left out of the comparison:
- topics that are wall-clock by design: heartbeats, lifecycle transition
  events, lockstep acks, status messages that carry computation times or ages;
- the tag column (a sample taken one drain early and held is the same input);
- the last samples of a run: a run stops between ticks, so the shorter trace
  is compared with the same length of the longer one.
Nodes that do not acknowledge ticks (the plant, observers) follow /clock
asynchronously and receive topics in arrival order: for them each topic is
compared as a sequence of its own, without the time column and without
the /clock they receive (the coordinator re-sends a tick every 200 ms).
"""
import os
import re
import sys

NOISE = re.compile(r"^(/heartbeat|/[A-Za-z0-9_]+/transition_event|/lockstep/ack|/rosout|/parameter_events|"
                   r"/controller/status|/safety/status|/safety/events|/plant/fault_status)$")


def read(path):
    """Returns (rows without the noise topics, whether the node acknowledges ticks)."""
    rows, acknowledges = [], False
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) != 5:
                continue
            if parts[1] == "P" and parts[2] == "/lockstep/ack":
                acknowledges = True
            if not NOISE.match(parts[2]):
                rows.append(parts)
    return rows, acknowledges


def by_topic(rows):
    """Each (kind, topic)'s payload hashes, in trace order."""
    groups = {}
    for r in rows:
        groups.setdefault((r[1], r[2]), []).append(r[4])
    return groups


def first_difference(a, b):
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return i
    return None


def compare(path_a, path_b):
    (a, lockstep), (b, _) = read(path_a), read(path_b)
    if lockstep:
        sa = [(r[0], r[1], r[2], r[4]) for r in a]
        sb = [(r[0], r[1], r[2], r[4]) for r in b]
        i = first_difference(sa, sb)
        if i is None:
            return True, "identical (%d samples compared)" % min(len(sa), len(sb))
        return False, "parts at sample %d: %s | %s" % (i + 1, " ".join(sa[i]), " ".join(sb[i]))
    ga, gb = by_topic(a), by_topic(b)
    total = 0
    for kind, topic in sorted(set(ga) | set(gb)):
        if kind == "D" and topic == "/clock":  # re-sent ticks arrive as wall time has it
            continue
        sa, sb = ga.get((kind, topic), []), gb.get((kind, topic), [])
        i = first_difference(sa, sb)
        if i is not None:
            return False, "%s %s parts at its sample %d" % (kind, topic, i + 1)
        total += min(len(sa), len(sb))
    return True, "identical (%d samples compared, per topic)" % total


def main():
    if len(sys.argv) != 3 or not all(os.path.isdir(d) for d in sys.argv[1:]):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    ok = True
    for name in sorted(os.listdir(sys.argv[1])):
        if not name.endswith(".trace"):
            continue
        other = os.path.join(sys.argv[2], name)
        if not os.path.exists(other):
            print("%s: only in %s" % (name, sys.argv[1]))
            ok = False
            continue
        same, text = compare(os.path.join(sys.argv[1], name), other)
        ok = ok and same
        print("%s: %s" % (name, text))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
