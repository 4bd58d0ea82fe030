"""Episode starts of the vector env: one generator per env, drawn all or nothing, on threads.

:class:`EpisodeStarts` owns the N generators of a :class:`~.vector_env.SuspensionVectorEnv`
and draws new episodes for some of its envs (:meth:`.EpisodeBatch.draw`). A draw changes
nothing but the generators' states and restores them if any env's draw fails, so with
:meth:`EpisodeStarts.commit` after it an episode start is all or nothing. Road synthesis
(numpy FFTs, which release the GIL) is most of an episode start; many starts at once (from
:data:`THREADED_STARTS_MIN`) run on threads, each env with its own generator, so no number
changes.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor, wait
from typing import Any

import numpy as np
from gymnasium.utils import seeding

from .episode import Episode, EpisodeBatch

__all__ = ["EpisodeStarts", "THREADED_STARTS_MIN", "Drawn"]

THREADED_STARTS_MIN = 16  # episode starts at once from which they run on threads
#: what :meth:`EpisodeStarts.draw` returns: the generators made (seeded, or where an env had
#: none) by env index, and the episodes in the order of the envs asked for
Drawn = tuple[dict[int, np.random.Generator], list[Episode]]


class EpisodeStarts:
    """The generators of ``batch``'s envs and the draws of their new episodes.

    Parameters
    ----------
    batch : EpisodeBatch
        The envs' arrays (episodes are drawn with its ``draw`` and committed with its ``commit``).
    threads : int
        Threads for many starts at once (fewer than 2: always serial).
    """

    def __init__(self, batch: EpisodeBatch, threads: int) -> None:
        self.batch, self.threads = batch, int(threads)
        self.generators: list[np.random.Generator | None] = [None] * batch.n
        self._pool: ThreadPoolExecutor | None = None

    def generator(self, i: int) -> np.random.Generator:
        """Env ``i``'s generator (created with a random seed if it had none)."""
        rng = self.generators[i]
        if rng is None:
            rng, _ = seeding.np_random()
            self.generators[i] = rng
        return rng

    def set_generators(self, value: Iterable[np.random.Generator]) -> None:
        """Replace every env's generator (``VectorEnv.np_random``'s setter)."""
        generators = list(value)
        if len(generators) != self.batch.n or not all(
            isinstance(g, np.random.Generator) for g in generators
        ):
            raise ValueError(f"np_random must be a sequence of {self.batch.n} numpy Generators")
        self.generators = list[np.random.Generator | None](generators)

    def draw(self, envs: list[int], seeds: Sequence[int | None], options: Sequence[Any]) -> Drawn:
        """New episodes for ``envs`` (one seed, None keeping a generator, and one options dict
        or None each); on failure every generator is restored and the first error raised."""
        made: dict[int, np.random.Generator] = {}
        for i, seed in zip(envs, seeds, strict=True):
            if seed is not None or self.generators[i] is None:
                made[i], _ = seeding.np_random(seed)  # raises on a bad seed
        generators = [made[i] if i in made else self.generator(i) for i in envs]
        kept = [rng for i, rng in zip(envs, generators, strict=True) if i not in made]
        saved = [rng.bit_generator.state for rng in kept]
        draw = self.batch.draw
        futures: list[Future[Episode]] = []
        pairs = list(zip(generators, options, strict=True))
        try:
            if len(envs) < THREADED_STARTS_MIN or self.threads < 2:
                episodes = [draw(rng, opts) for rng, opts in pairs]
            else:
                if self._pool is None:
                    self._pool = ThreadPoolExecutor(self.threads)
                futures = [self._pool.submit(draw, rng, opts) for rng, opts in pairs]
                wait(futures)
                episodes = [future.result() for future in futures]
        except BaseException:
            for future in futures:  # none may draw from a generator while it is restored
                future.cancel()
            wait(futures)
            for rng, state in zip(kept, saved, strict=True):
                rng.bit_generator.state = state
            raise
        return made, episodes

    def commit(self, envs: list[int], drawn: Drawn) -> None:
        """Make the episodes of :meth:`draw` the envs' (cannot fail)."""
        made, episodes = drawn
        for i, rng in made.items():
            self.generators[i] = rng
        commit = self.batch.commit
        for i, episode in zip(envs, episodes, strict=True):
            commit(i, episode)

    @property
    def threads_started(self) -> bool:
        """The threads that draw many episodes at once are running."""
        return self._pool is not None

    def close(self) -> None:
        """Stop the threads."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def __getstate__(self) -> dict[str, Any]:
        # copy.deepcopy and pickle: threads are not copied (the copy starts its own if needed)
        state = self.__dict__.copy()
        state["_pool"] = None
        return state
