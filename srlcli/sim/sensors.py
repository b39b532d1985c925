"""Camera and lidar: small functions from a sensor pose to a reading, over one pybullet client."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet

from srlcli.schema import CameraConfig, LidarConfig

# Collision filter group of the room's bodies; the robot is put in another group so rays never hit it.
ROOM_GROUP = 1
ROBOT_GROUP = 2


def vertical_fov_deg(hfov_deg: float, width: int, height: int) -> float:
    """Returns the vertical field of view that goes with a horizontal one on a width x height image."""
    half = math.radians(hfov_deg) / 2.0
    return math.degrees(2.0 * math.atan(math.tan(half) * height / width))


def area_downsample(image: np.ndarray, scale: int) -> np.ndarray:
    """Returns the [H, W, C] uint8 image averaged over scale x scale blocks of an [H*s, W*s, C] image.

    Block means are rounded half up. Summing the scale^2 strided views in uint16 is several times faster
    than a float mean over a reshaped view (this runs on every env step).
    """
    if scale == 1:
        return image.astype(np.uint8, copy=False)
    acc = np.zeros((image.shape[0] // scale, image.shape[1] // scale, image.shape[2]), dtype=np.uint16)
    for i in range(scale):
        for j in range(scale):
            acc += image[i::scale, j::scale]
    n = scale * scale
    return ((acc + n // 2) // n).astype(np.uint8)


@dataclass
class Camera:
    """A forward-looking pinhole camera rendered headless with pybullet's TinyRenderer."""

    cfg: CameraConfig
    client: int
    shading: bool = True

    def __post_init__(self) -> None:
        s = self.cfg.render_scale
        self._render_w, self._render_h = self.cfg.width_px * s, self.cfg.height_px * s
        fov_v = vertical_fov_deg(self.cfg.hfov_deg, self.cfg.width_px, self.cfg.height_px)
        self._projection = pybullet.computeProjectionMatrixFOV(
            fov_v, self.cfg.width_px / self.cfg.height_px, self.cfg.near_m, self.cfg.far_m,
            physicsClientId=self.client,
        )
        if self.shading:
            # Directional light: walls facing different ways get different shades, as in Gazebo.
            self._light = dict(lightDirection=[0.6, 0.35, 1.0], lightAmbientCoeff=0.55,
                               lightDiffuseCoeff=0.45, lightSpecularCoeff=0.0)
        else:
            # Ambient light only: every face of one colour has exactly one shade.
            self._light = dict(lightDirection=[0.0, 0.0, 1.0], lightAmbientCoeff=1.0,
                               lightDiffuseCoeff=0.0, lightSpecularCoeff=0.0)

    def read(self, x: float, y: float, z: float, yaw: float) -> np.ndarray:
        """Returns the [height_px, width_px, 3] uint8 image seen from (x, y, z) looking along yaw."""
        eye = (x, y, z)
        look = (x + math.cos(yaw), y + math.sin(yaw), z)
        view = pybullet.computeViewMatrix(eye, look, (0.0, 0.0, 1.0), physicsClientId=self.client)
        _, _, rgba, _, _ = pybullet.getCameraImage(
            self._render_w, self._render_h, view, self._projection,
            shadow=0, renderer=pybullet.ER_TINY_RENDERER, flags=pybullet.ER_NO_SEGMENTATION_MASK,
            physicsClientId=self.client, **self._light,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(self._render_h, self._render_w, 4)[:, :, :3]
        return area_downsample(rgb, self.cfg.render_scale)


@dataclass
class Lidar:
    """A planar 360-degree scanner: num_beams rays, beam 0 straight ahead, counter-clockwise."""

    cfg: LidarConfig
    client: int

    def __post_init__(self) -> None:
        n = self.cfg.num_beams
        self.beam_angles = np.arange(n) * (2.0 * math.pi / n)

    def read(self, x: float, y: float, z: float, yaw: float, rng: np.random.Generator | None = None) -> np.ndarray:
        """Returns [num_beams] float32 ranges in metres from (x, y, z); misses read max_range_m.

        Readings are clipped to [min_range_m, max_range_m]; Gaussian noise (noise_std_m) is added to hits.
        """
        max_r = self.cfg.max_range_m
        angles = yaw + self.beam_angles
        origin = np.array([x, y, z])
        ends = np.stack([x + max_r * np.cos(angles), y + max_r * np.sin(angles), np.full_like(angles, z)], axis=1)
        starts = np.broadcast_to(origin, ends.shape)
        hits = pybullet.rayTestBatch(starts.tolist(), ends.tolist(), collisionFilterMask=ROOM_GROUP,
                                     physicsClientId=self.client)
        fraction = np.fromiter((h[2] for h in hits), dtype=np.float64, count=len(hits))
        ranges = fraction * max_r
        if self.cfg.noise_std_m > 0 and rng is not None:
            hit = fraction < 1.0
            ranges[hit] += rng.normal(0.0, self.cfg.noise_std_m, size=int(hit.sum()))
        return np.clip(ranges, self.cfg.min_range_m, max_r).astype(np.float32)
