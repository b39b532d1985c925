"""A room and a TurtleBot3 Waffle Pi in their own pybullet DIRECT client."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient

from srlcli.paths import asset_path
from srlcli.schema import BlockConfig, CueConfig, DriveMode, EnvConfig, RobotConfig, WallConfig, wall_extent
from srlcli.sim import quiet_stdout
from srlcli.sim.kinematics import unicycle_step, wheel_speeds
from srlcli.sim.sensors import ROBOT_GROUP, ROOM_GROUP, Camera, Lidar


@dataclass
class Pose:
    x: float
    y: float
    theta: float


def _quat_yaw(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


class World:
    """Owns one pybullet client: the room's static bodies, the robot, its camera and lidar."""

    def __init__(self, room: EnvConfig, robot: RobotConfig):
        self.room, self.robot_cfg = room, robot
        with quiet_stdout():  # pybullet prints its argv on connect
            self.bullet = BulletClient(connection_mode=pybullet.DIRECT)
        self.client = self.bullet._client
        b = self.bullet
        b.setGravity(0.0, 0.0, -9.81)
        b.setTimeStep(robot.physics_dt_s)
        self._room_bodies = [self._add_floor()]
        self._room_bodies += [self._add_wall(w) for w in room.walls]
        self._room_bodies += [self._add_block(blk) for blk in room.blocks]
        for body in self._room_bodies:
            b.setCollisionFilterGroupMask(body, -1, ROOM_GROUP, ROOM_GROUP | ROBOT_GROUP)
        # cue panels have no collision shape: the camera sees them, the lidar and the robot do not
        self._cues = [(self._add_cue(cue), cue) for cue in room.cues or []]
        self._shown: list[tuple[float, ...]] = [()] * len(self._cues)
        self.show_cues(room.target, 0)

        start = room.start
        self.robot = b.loadURDF(str(asset_path(robot.urdf)), [start.x, start.y, 0.0], _quat_yaw(start.theta_rad),
                                flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        joints = {b.getJointInfo(self.robot, j)[1].decode(): j for j in range(b.getNumJoints(self.robot))}
        self._wheels = [joints["wheel_left_joint"], joints["wheel_right_joint"]]
        for link in [-1, *joints.values()]:
            b.setCollisionFilterGroupMask(self.robot, link, ROBOT_GROUP, ROOM_GROUP)
        for name in ("caster_back_left_joint", "caster_back_right_joint"):
            b.changeDynamics(self.robot, joints[name], lateralFriction=0.0, rollingFriction=0.0,
                             spinningFriction=0.0)
        for wheel in self._wheels:
            b.changeDynamics(self.robot, wheel, lateralFriction=1.0)
        # Sensor mounts come from the URDF's fixed joints, one source of truth. pybullet reports a joint's
        # frame relative to the parent's centre of mass, so add the base's inertial offset back.
        base_com = np.array(b.getDynamicsInfo(self.robot, -1)[3])
        self._base_com = base_com
        self.lidar_mount = base_com + np.array(b.getJointInfo(self.robot, joints["scan_joint"])[14])
        self.camera_mount = base_com + np.array(b.getJointInfo(self.robot, joints["camera_joint"])[14])

        self.camera = Camera(robot.camera, self.client, shading=room.shading)
        self.lidar = Lidar(robot.lidar, self.client)
        self.pose = Pose(start.x, start.y, start.theta_rad)

    # -- building the room -------------------------------------------------------------------------------
    def _add_floor(self) -> int:
        b = self.bullet
        xs, ys = self.extent()
        half = [0.5 * (xs[1] - xs[0]) + 1.0, 0.5 * (ys[1] - ys[0]) + 1.0, 0.01]
        centre = [0.5 * (xs[0] + xs[1]), 0.5 * (ys[0] + ys[1]), -0.01]
        col = b.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        vis = b.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=[*self.room.floor_color, 1.0])
        return b.createMultiBody(0.0, col, vis, basePosition=centre)

    def _add_wall(self, wall: WallConfig) -> int:
        b = self.bullet
        (x0, y0), (x1, y1) = wall.start, wall.end
        length = math.hypot(x1 - x0, y1 - y0)
        # Extend by half a thickness at each end so walls meeting at a corner close it.
        half = [0.5 * (length + wall.thickness_m), 0.5 * wall.thickness_m, 0.5 * wall.height_m]
        col = b.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        vis = b.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=[*wall.color, 1.0])
        yaw = math.atan2(y1 - y0, x1 - x0)
        return b.createMultiBody(0.0, col, vis, basePosition=[0.5 * (x0 + x1), 0.5 * (y0 + y1), half[2]],
                                 baseOrientation=_quat_yaw(yaw))

    def _add_block(self, block: BlockConfig) -> int:
        b = self.bullet
        half = [0.5 * s for s in block.size_m]
        col = b.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half) if block.collision else -1
        vis = b.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=[*block.color, 1.0])
        return b.createMultiBody(0.0, col, vis, basePosition=[block.center[0], block.center[1], half[2]],
                                 baseOrientation=_quat_yaw(block.yaw_rad))

    def _add_cue(self, cue: CueConfig) -> int:
        b = self.bullet
        half = [0.5 * s for s in cue.size_m]
        vis = b.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=[*cue.colors[0], 1.0])
        return b.createMultiBody(0.0, -1, vis, basePosition=[cue.center[0], cue.center[1], half[2]],
                                 baseOrientation=_quat_yaw(cue.yaw_rad))

    def show_cues(self, target: int, step: int) -> None:
        """Colours every cue panel as it is seen at an episode's ``step`` (0: the reset) with target ``target``
        active: that target's colour, or its hidden colour after its visible steps."""
        for i, (body, cue) in enumerate(self._cues):
            shown = cue.visible_steps is None or step < cue.visible_steps
            color = tuple(cue.colors[target] if shown else cue.hidden_color)
            if color != self._shown[i]:
                self.bullet.changeVisualShape(body, -1, rgbaColor=[*color, 1.0])
                self._shown[i] = color

    def extent(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Returns ((x_min, x_max), (y_min, y_max)) of the walls' centre lines."""
        return wall_extent(self.room)

    # -- moving the robot --------------------------------------------------------------------------------
    def reset_robot(self, pose: Pose) -> None:
        """Places the robot at ``pose`` at rest."""
        self.pose = Pose(pose.x, pose.y, pose.theta)
        self._place_base(pose.x, pose.y, pose.theta)
        if self.robot_cfg.drive == DriveMode.wheels:
            self.bullet.resetBaseVelocity(self.robot, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
            for wheel in self._wheels:
                self.bullet.resetJointState(self.robot, wheel, 0.0, 0.0)

    def _place_base(self, x: float, y: float, theta: float) -> None:
        # pybullet's base position is the base's centre of mass, not the URDF root link (the footprint).
        c, s = math.cos(theta), math.sin(theta)
        com = self._base_com
        self.bullet.resetBasePositionAndOrientation(
            self.robot, [x + c * com[0] - s * com[1], y + s * com[0] + c * com[1], com[2]], _quat_yaw(theta))

    def drive(self, v: float, w: float, dt: float) -> Pose:
        """Holds body velocities (v, w) for dt seconds and returns the new pose."""
        if self.robot_cfg.drive == DriveMode.kinematic:
            x, y, theta = unicycle_step(self.pose.x, self.pose.y, self.pose.theta, v, w, dt)
            self.pose = Pose(x, y, theta)
            self._place_base(x, y, theta)
            return self.pose
        return self._drive_wheels(v, w, dt)

    def _drive_wheels(self, v: float, w: float, dt: float) -> Pose:
        b, cfg = self.bullet, self.robot_cfg
        left, right = wheel_speeds(v, w, cfg.wheel_radius_m, cfg.wheel_separation_m)
        b.setJointMotorControlArray(self.robot, self._wheels, pybullet.VELOCITY_CONTROL,
                                    targetVelocities=[left, right], forces=[cfg.wheel_max_torque_nm] * 2)
        for _ in range(max(1, round(dt / cfg.physics_dt_s))):
            b.stepSimulation()
        com, quat = b.getBasePositionAndOrientation(self.robot)
        rot = np.array(b.getMatrixFromQuaternion(quat)).reshape(3, 3)
        x, y, _ = (np.array(com) - rot @ self._base_com).tolist()
        theta = b.getEulerFromQuaternion(quat)[2]
        self.pose = Pose(x, y, theta)
        return self.pose

    # -- sensing ----------------------------------------------------------------------------------------
    def _mount_pose(self, mount: np.ndarray) -> tuple[float, float, float]:
        c, s = math.cos(self.pose.theta), math.sin(self.pose.theta)
        return (self.pose.x + c * mount[0] - s * mount[1], self.pose.y + s * mount[0] + c * mount[1], mount[2])

    def read_camera(self) -> np.ndarray:
        """Returns the camera image [H, W, 3] uint8 at the current pose."""
        return self.camera.read(*self._mount_pose(self.camera_mount), self.pose.theta)

    def read_lidar(self, rng: np.random.Generator | None = None) -> np.ndarray:
        """Returns the lidar ranges [num_beams] float32 at the current pose."""
        return self.lidar.read(*self._mount_pose(self.lidar_mount), self.pose.theta, rng)

    def close(self) -> None:
        if self.bullet is not None:
            self.bullet.disconnect()
            self.bullet = None
