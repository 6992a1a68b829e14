"""``standard_normal``: the sensors' Gaussian noise, the numbers ``random.Random.gauss`` draws.

The standard library's ``gauss`` draws two uniforms with ``random()``, turns them into two normal
deviates (Box-Muller) and keeps the second for the next call: about 2,000 instructions a draw
under callgrind, and the sensors draw several every loop. ``standard_normal`` draws the same
numbers ``BLOCK`` at a time, from one ``getrandbits`` call that takes the generator's 32-bit
words for the whole block; numpy makes each two words into the uniform ``random()`` makes of them
(53 bits: the first word's top 27, the second's top 26) and each two uniforms into a Box-Muller
pair, and ``next()`` hands them out one at a time: about 1,000 instructions a draw. The uniforms
are ``random()``'s exactly; numpy's ``log``, ``cos`` and ``sin`` may differ from libm's in the
last bit. A generator class with its own ``random()`` (``random.SystemRandom``, a subclass) has
its uniforms drawn with it. A sensor draws all its noise from one such iterator, which then owns
its generator: the generator runs up to a block ahead of the deviates handed out.
"""

from __future__ import annotations

import random
from collections.abc import Iterator
from itertools import chain
from math import tau

import numpy as np

#: Deviates drawn at a time (even: Box-Muller makes them in pairs).
BLOCK = 1024

#: ``random()``'s scale: its 53 bits as a fraction of 1.
_TWO_TO_53 = 9007199254740992.0


def _uniforms(rng: random.Random) -> np.ndarray:
    """The next ``BLOCK`` numbers ``rng.random()`` would return: from the Mersenne Twister's
    words (two a uniform), or from ``random()`` itself when ``rng``'s class has its own."""
    if type(rng).random is not random.Random.random:
        return np.array([rng.random() for _ in range(BLOCK)])
    words = np.frombuffer(rng.getrandbits(64 * BLOCK).to_bytes(8 * BLOCK, "little"), "<u4")
    return ((words[0::2] >> 5) * 67108864.0 + (words[1::2] >> 6)) / _TWO_TO_53


def _block(rng: random.Random) -> list[float]:
    """The next ``BLOCK`` deviates ``rng.gauss()`` would return (mean 0, standard deviation 1):
    two uniforms a pair."""
    uniforms = _uniforms(rng)
    angle = uniforms[0::2] * tau
    radius = np.sqrt(-2.0 * np.log(1.0 - uniforms[1::2]))
    deviates = np.empty(BLOCK)
    deviates[0::2] = np.cos(angle) * radius
    deviates[1::2] = np.sin(angle) * radius
    return deviates.tolist()


def _blocks(rng: random.Random) -> Iterator[list[float]]:
    while True:
        yield _block(rng)


def standard_normal(rng: random.Random) -> Iterator[float]:
    """The deviates (mean 0, standard deviation 1) that ``rng.gauss()`` would return, in turn:
    ``next(deviates)`` draws one."""
    return chain.from_iterable(_blocks(rng))
