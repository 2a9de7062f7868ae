"""Batches of setups of one car solved as one array problem (``solve_setups``)."""

from __future__ import annotations

from .batch import SetupBatchResult, solve_setups

__all__ = ["SetupBatchResult", "solve_setups"]
