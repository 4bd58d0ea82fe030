"""The vector env's ``infos``: built from the step kernel's arrays as ``SyncVectorEnv`` builds them.

``SyncVectorEnv`` turns the N single envs' info dicts into one dict of arrays: each key's values
in an array of N (zero, or None for objects, where an env has no such key) and a boolean mask
``"_<key>"`` saying which envs have it; nested dicts (``reward_terms``) the same way, recursively.
:func:`sync_infos` builds exactly that, a few numpy operations per key instead of N dicts.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..rewards import TERMS
from .step_kernel import TERM_COLUMNS

__all__ = ["sync_infos"]


def sync_infos(batch, keys, failure_penalty: float, started, stepped, failed) -> dict[str, Any]:
    """The ``infos`` of one vector step (or reset).

    Parameters
    ----------
    batch : EpisodeBatch
        The batch after the kernel call.
    keys : (tuple of str, list of int)
        The single env's scalar info keys and their columns in ``batch.info``.
    failure_penalty : float
        Reward term of a failure (minus the failure weight).
    started, stepped : ndarray of bool, shape (N,)
        Envs that started an episode (reset info) and that stepped without failing.
    failed : ndarray of bool, shape (N,), or None
        Envs whose step failed (info ``failure`` and the failure reward term).
    """
    names, columns = keys
    infos: dict[str, Any] = {}
    physical = started | stepped
    if physical.any():
        _put_block(infos, names, batch.info[:, columns], physical)
    has_failed = failed is not None and failed.any()
    if stepped.any() or has_failed:
        terms: dict[str, Any] = {}
        if stepped.any():
            _put_block(terms, TERMS, batch.info[:, TERM_COLUMNS], stepped)
        if has_failed:
            _put(terms, "failure", np.where(failed, failure_penalty, 0.0), failed)
        _put(infos, "reward_terms", terms, stepped | (failed if has_failed else False))
    if has_failed:
        _put(infos, "failure", _objects(failed, batch.failure_reason), failed)
    if started.any():
        _put(infos, "road", _objects(started, lambda i: batch.roads[i]), started)
        _put(infos, "speed_mps", np.where(started, batch.speeds, 0.0), started)
    return infos


def _objects(mask: np.ndarray, value_of) -> np.ndarray:
    """Object array with ``value_of(i)`` where ``mask`` is set and None elsewhere."""
    out = np.full(mask.shape, None, dtype=object)
    for i in np.flatnonzero(mask):
        out[i] = value_of(i)
    return out


def _put(infos: dict[str, Any], key: str, value: Any, mask: np.ndarray) -> None:
    infos[key], infos[f"_{key}"] = value, np.array(mask, dtype=bool)


def _put_block(infos: dict[str, Any], keys, columns: np.ndarray, mask: np.ndarray) -> None:
    """:func:`_put` for the columns of a (N, len(keys)) block (zero where ``mask`` is False)."""
    values = np.ascontiguousarray(columns.T)
    if not mask.all():
        values[:, ~mask] = 0.0
    masks = np.repeat(mask[None, :], len(keys), axis=0)
    for key, value, key_mask in zip(keys, values, masks, strict=True):
        infos[key], infos[f"_{key}"] = value, key_mask
