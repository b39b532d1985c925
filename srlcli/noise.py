"""Ornstein-Uhlenbeck exploration noise (eq. 4.1), shared by data collection and DDPG."""

from __future__ import annotations

import numpy as np


class OrnsteinUhlenbeckNoise:
    """Eq. 4.1: x_{n+1} = x_n + theta * (mu - x_n) * dt + sigma * sqrt(dt) * N(0, 1), per dimension.

    As in OpenAI baselines, ``reset`` puts the process back at zero; ``sigma`` may be changed between
    calls (DDPG decays it over episodes).
    """

    def __init__(self, size: int, theta: float, sigma: float, rng: np.random.Generator, mu: float = 0.0,
                 dt: float = 1.0):
        self.size, self.theta, self.sigma, self.mu, self.dt = size, theta, sigma, mu, dt
        self.rng = rng
        self.x = np.zeros(size)

    def reset(self) -> None:
        self.x = np.zeros(self.size)

    def __call__(self) -> np.ndarray:
        """Returns the next sample x_{n+1} [size]."""
        self.x = (self.x + self.theta * (self.mu - self.x) * self.dt
                  + self.sigma * np.sqrt(self.dt) * self.rng.standard_normal(self.size))
        return self.x.copy()
