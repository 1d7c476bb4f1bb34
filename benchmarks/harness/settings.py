"""How hard a benchmark times: :class:`Settings` and the quick, full and tiny presets."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Settings:
    """How hard to time.

    Attributes:
        repeats: rounds; every variant is timed once per round (shuffled order).
        batch_ns: target duration of one timed batch of calls [ns].
        warmup_ns: time spent calling a variant before calibrating it [ns].
        max_number: largest batch (calls per timed batch).
    """

    repeats: int
    batch_ns: int
    warmup_ns: int
    max_number: int = 1_000_000


# Short batches, many rounds: on a shared machine the scheduler takes the CPU away in slices of
# a few ms; a 0.2 ms batch is rarely interrupted, so the median over the rounds is the time of an
# uninterrupted batch (long batches are interrupted in proportion to their length, which biases
# the variants whose batches are longest).
QUICK = Settings(repeats=21, batch_ns=200_000, warmup_ns=2_000_000)
FULL = Settings(repeats=201, batch_ns=200_000, warmup_ns=20_000_000)
# Tiny: one short round, for the test that runs every benchmark once (it checks that they run and
# verify, not what they measure).
TINY = Settings(repeats=2, batch_ns=20_000, warmup_ns=20_000)


def settings_for(quick: bool, tiny: bool = False) -> Settings:
    return TINY if tiny else QUICK if quick else FULL
