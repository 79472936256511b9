"""A progress bar of a batch (tqdm): jobs done, counts by status, rate and ETA."""

from __future__ import annotations

from collections import Counter

__all__ = ["Progress"]


class Progress:
    """A tqdm bar on stderr over ``total`` jobs, with the count of each status so far.

    ``describe(result)`` names the last job finished (default: its id)."""

    def __init__(self, total: int, *, stream=None, describe=None, unit: str = "job"):
        from tqdm import tqdm

        self.counts: Counter = Counter()
        self.describe = describe or (lambda r: str(r["id"]))
        self.bar = tqdm(total=total, unit=unit, file=stream, dynamic_ncols=True, mininterval=0.5, smoothing=0.1)

    def update(self, result: dict) -> None:
        """Count one finished job."""
        self.counts[result["status"]] += 1
        tally = " ".join(f"{s} {n}" for s, n in sorted(self.counts.items()))
        self.bar.set_postfix_str(f"{tally}; last {self.describe(result)} {result['status']}", refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
