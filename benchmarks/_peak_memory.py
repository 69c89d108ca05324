"""Resident memory of this process from /proc/self/status (Linux), for the memory runs.

The benchmarks measure peaks in a fresh process (``VmHWM`` starts again at exec).
``getrusage``'s ``ru_maxrss`` is not used: Linux carries it over from the parent across
fork/exec, so a child would report the benchmark's own peak.
"""

from __future__ import annotations


def status(key: str) -> int:
    """``VmRSS`` (now) or ``VmHWM`` (peak) of this process, bytes."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    raise RuntimeError(key + " not in /proc/self/status")
