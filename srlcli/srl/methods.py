"""The other SRL methods beside the robotic priors (SRL Zoo, araffin/srl-zoo; docs/methods.md): their losses, one
function per formula, the training-only heads that compute them, and the PCA fit.

A prior set's ``objective`` weighs methods by name. A method looks at an anchor's own transition only
(o_t, o_{t+1}, a_t, r_{t+1} and the states s_t, s_{t+1}), never at a partner; ``supervised`` alone reads the
ground-truth pose. The heads (decoder, inverse, forward and reward models, the VAE's log-variance) train with
the encoder and are left out of encoder.pt: train-rl needs the encoder alone.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor, nn

from srlcli.errors import SrlError
from srlcli.srl.encoders import ObservationSpec, PcaEncoder

# Keyed on srlcli.schema.srl.METHOD_NAMES, in its order: each method's loss terms (its losses.csv columns).
METHODS = {"autoencoder": ("autoencoder",), "vae": ("vae_reconstruction", "vae_kl"), "inverse": ("inverse",),
           "forward": ("forward",), "reward": ("reward",), "supervised": ("supervised",)}


def reconstruction(o_hat: dict[str, Tensor], o: dict[str, Tensor]) -> Tensor:
    """Autoencoder: the mean squared error of each sensor's reconstruction, summed over the sensors (camera,
    lidar: [B, values] each, in [0, 1]), so that 40 beams weigh as much as 2304 pixel values."""
    return sum(F.mse_loss(o_hat[k], o[k]) for k in o)


def vae_reconstruction(o_hat: dict[str, Tensor], o: dict[str, Tensor]) -> Tensor:
    """VAE: -log p(o | z) up to constants for a unit-variance Gaussian decoder: the squared error summed over
    every camera value and lidar beam, mean over the batch (SRL Zoo's generationLoss sums it)."""
    return sum(((o_hat[k] - o[k]) ** 2).sum(dim=1).mean() for k in o)


def kl_divergence(mu: Tensor, logvar: Tensor) -> Tensor:
    """KL(N(mu, exp(logvar)) || N(0, I)) = -1/2 sum_d (1 + logvar_d - mu_d^2 - exp(logvar_d)), summed over the
    state dimensions, mean over the batch (Kingma & Welling 2014, appendix B); mu [B, d], logvar [d] or [B, d]."""
    return (-0.5 * (1 + logvar - mu**2 - logvar.exp()).sum(dim=-1)).mean()


def inverse_model(a1_hat: Tensor, a1: Tensor) -> Tensor:
    """Inverse model: the mean squared error of a_t predicted from (s_t, s_{t+1}), [B, 2] (continuous actions;
    SRL Zoo's discrete actions take a cross-entropy instead)."""
    return F.mse_loss(a1_hat, a1)


def forward_model(s1_next_hat: Tensor, s1_next: Tensor) -> Tensor:
    """Forward model: the mean squared error of s_{t+1} predicted from (s_t, a_t), [B, d] (SRL Zoo's
    forwardModelLoss)."""
    return F.mse_loss(s1_next_hat, s1_next)


def reward_model(r1_hat: Tensor, r1: Tensor) -> Tensor:
    """Reward model: the mean squared error of r_{t+1} predicted from (s_t, s_{t+1}), [B] (SRL Zoo's
    rewardModelLoss, as a regression)."""
    return F.mse_loss(r1_hat, r1)


def supervised(s1: Tensor, pose1: Tensor) -> Tensor:
    """The supervised ceiling: the mean squared error of the first P state dimensions against the P values of
    the ground-truth pose (x, y, theta in a room; the trainer standardises each), [B, P]. The only loss that
    reads the ground truth (SRL Zoo's supervised baseline)."""
    p = min(s1.shape[1], pose1.shape[1])
    return F.mse_loss(s1[:, :p], pose1[:, :p])


def mlp(width_in: int, hidden: Sequence[int], width_out: int) -> nn.Sequential:
    """Linear layers through ``hidden`` with ReLU between them, the last one linear."""
    layers: list[nn.Module] = []
    for size in hidden:
        layers += [nn.Linear(width_in, size), nn.ReLU()]
        width_in = size
    return nn.Sequential(*layers, nn.Linear(width_in, width_out))


def observation_targets(obs: dict[str, Tensor], spec: ObservationSpec) -> dict[str, Tensor]:
    """What a decoder reconstructs: camera / 255 [B, H * W * 3] and lidar / max range [B, beams], as the
    encoders scale them (the lidar left out without one)."""
    targets = {"camera": obs["camera"].reshape(obs["camera"].shape[0], -1).float() / 255.0}
    if spec.lidar_beams:
        targets["lidar"] = obs["lidar"].float() / spec.lidar_max_range_m
    return targets


class MethodHeads(nn.Module):
    """The training-only networks of a prior set's ``objective``; ``losses`` returns each of its loss terms and
    ``weights`` their weights (the method's, times vae_beta for the KL)."""

    def __init__(self, objective: dict[str, float], spec: ObservationSpec, state_dim: int, action_dim: int,
                 vae_beta: float = 1.0, decoder_hidden: Sequence[int] = (50, 50),
                 model_hidden: Sequence[int] = (32, 16)):
        super().__init__()
        unknown = set(objective) - set(METHODS)
        if unknown:
            raise ValueError(f"unknown SRL methods {sorted(unknown)}; known: {', '.join(METHODS)}")
        self.objective, self.spec = dict(objective), spec
        self.sizes = {"camera": int(np.prod(spec.camera_shape))}
        if spec.lidar_beams:
            self.sizes["lidar"] = int(spec.lidar_beams)
        # Built in a fixed order, so a seed gives the same heads whatever order the config lists the methods in.
        if {"autoencoder", "vae"} & set(objective):
            self.decoder = mlp(state_dim, list(decoder_hidden), sum(self.sizes.values()))
        if "vae" in objective:
            # The encoder's output is the posterior mean; its variance is one learned log-variance per state
            # dimension, shared by all observations, so the encoder needs no second output (docs/methods.md).
            self.logvar = nn.Parameter(torch.zeros(state_dim))
        if "inverse" in objective:
            self.inverse = mlp(2 * state_dim, list(model_hidden), action_dim)
        if "forward" in objective:
            self.forward_net = mlp(state_dim + action_dim, list(model_hidden), state_dim)
        if "reward" in objective:
            self.reward = mlp(2 * state_dim, list(model_hidden), 1)
        self.weights = {term: float(weight) * (vae_beta if term == "vae_kl" else 1.0)
                        for method, weight in objective.items() for term in METHODS[method]}

    @property
    def needs_observations(self) -> bool:
        return hasattr(self, "decoder")

    @property
    def needs_pose(self) -> bool:
        return "supervised" in self.objective

    def decode(self, s: Tensor) -> dict[str, Tensor]:
        """The observation the decoder makes of states [B, d]: {"camera": [B, H * W * 3], "lidar": [B, beams]}."""
        return dict(zip(self.sizes, torch.split(self.decoder(s), list(self.sizes.values()), dim=1), strict=True))

    def predict_next(self, s1: Tensor, a1: Tensor) -> Tensor:
        """The forward model's s_{t+1}: s_t plus the change its MLP predicts from (s_t, a_t) (as SRL Zoo's)."""
        return s1 + self.forward_net(torch.cat([s1, a1], dim=1))

    def losses(self, s1: Tensor, s1_next: Tensor, a1: Tensor, r1: Tensor, o1: dict[str, Tensor] | None = None,
               o1_next: dict[str, Tensor] | None = None, pose1: Tensor | None = None,
               pose1_next: Tensor | None = None) -> dict[str, Tensor]:
        """Returns {loss term: unweighted value} for the anchors' states s1, s1_next [B, d], actions a1 [B, 2],
        rewards r1 [B] (r_{t+1}), observations o1, o1_next (reconstructing methods) and poses [B, P]
        (supervised). Reconstruction and supervision use both s_t and s_{t+1}, as SRL Zoo's autoencoders."""
        values: dict[str, Tensor] = {}
        both = torch.cat([s1, s1_next])
        if self.needs_observations:
            if o1 is None or o1_next is None:
                raise ValueError("the autoencoder and the VAE need the observations o1 and o1_next")
            target = {k: torch.cat([a, b]) for (k, a), b in
                      zip(observation_targets(o1, self.spec).items(), observation_targets(o1_next, self.spec).values(),
                          strict=True)}
        if "autoencoder" in self.objective:
            values["autoencoder"] = reconstruction(self.decode(both), target)
        if "vae" in self.objective:
            z = both + (0.5 * self.logvar).exp() * torch.randn_like(both)  # reparameterised sample of q(s | o)
            values["vae_reconstruction"] = vae_reconstruction(self.decode(z), target)
            values["vae_kl"] = kl_divergence(both, self.logvar)
        if "inverse" in self.objective:
            values["inverse"] = inverse_model(self.inverse(torch.cat([s1, s1_next], dim=1)), a1)
        if "forward" in self.objective:
            values["forward"] = forward_model(self.predict_next(s1, a1), s1_next)
        if "reward" in self.objective:
            values["reward"] = reward_model(self.reward(torch.cat([s1, s1_next], dim=1)).squeeze(1), r1)
        if "supervised" in self.objective:
            if pose1 is None or pose1_next is None:
                raise SrlError("method 'supervised' regresses the state onto the ground-truth pose, and this data "
                               "holds none (online retraining has no pose to read)")
            values["supervised"] = supervised(both, torch.cat([pose1, pose1_next]))
        return values


@torch.no_grad()
def fit_pca(encoder: PcaEncoder, observations: Callable[[Tensor], dict[str, Tensor]], n: int, seed: int,
            batch_size: int = 4096) -> float:
    """Fits ``encoder``'s mean and components to the PCA of the raw observations of samples 0..n-1
    (``observations(index)`` gives them), with sklearn's randomized solver seeded with ``seed``; returns the
    variance the projection leaves out, per observation value (the PCA's mean squared reconstruction error)."""
    from sklearn.decomposition import PCA  # loaded where a PCA is fitted, not where a fitted one is read (train-rl)

    device = encoder.mean.device
    x = torch.cat([encoder.flatten(observations(torch.arange(a, min(n, a + batch_size), device=device))).cpu()
                   for a in range(0, n, batch_size)]).numpy()
    pca = PCA(n_components=encoder.state_dim, svd_solver="randomized", random_state=seed).fit(x)
    encoder.mean.copy_(torch.as_tensor(pca.mean_, dtype=torch.float32))
    encoder.components.copy_(torch.as_tensor(pca.components_, dtype=torch.float32))
    # per column in blocks: the same values as one x.var(axis=0), without a float64 copy of x (2 GB of pendulum frames)
    variance = np.concatenate([x[:, a:a + 4096].var(axis=0, ddof=1, dtype=np.float64)
                               for a in range(0, x.shape[1], 4096)])
    left_out = float(variance.sum() - pca.explained_variance_.sum())
    return max(left_out, 0.0) / x.shape[1]
