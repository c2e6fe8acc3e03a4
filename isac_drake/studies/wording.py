"""Counts in words: "1 trial per roll", "2 trials per roll"; durations: "about 3 min"."""

from __future__ import annotations


def plural(n: int, noun: str, many: str | None = None) -> str:
    """`n` and the noun in the number it takes ("1 held-out position",
    "3 held-out positions"); `many`: an irregular plural."""
    return f"{n} {noun if n == 1 else (many or noun + 's')}"


def minutes(seconds: float) -> str:
    return f"{seconds / 60:.0f} min" if seconds >= 90 else f"{seconds:.0f} s"
