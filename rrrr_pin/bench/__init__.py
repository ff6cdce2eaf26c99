"""The benchmark: every solver and its peers, timed on the same targets in one run."""

from __future__ import annotations

from .peers import Peer, available_peers, ikpy_solver, rtb_ik_lm
from .suite import BATCH_SIZES, BenchReport, BenchRow, machine_info, run

__all__ = [
    "BenchRow",
    "BenchReport",
    "machine_info",
    "run",
    "BATCH_SIZES",
    "Peer",
    "available_peers",
    "rtb_ik_lm",
    "ikpy_solver",
]
