"""The head camera: pose, pinhole intrinsics, and rendering with pybullet.

Conventions (checked by ``tests/test_simulator_bullet.py`` against ``rayTest``):

* ``camera_to_world`` uses the OpenCV camera frame (x right, y down, z forward).
* Depth is metric z-depth along the optical axis, recovered from the non-linear depth
  buffer as ``z = f n / (f - (f - n) d)`` with the render planes ``n``, ``f``.
* Pixel centres differ between renderers. TinyRenderer maps pixel ``(v, u)`` to NDC
  ``x = 2u/W - 1``, ``y = 1 - 2(v + 1)/H``, so ``cx = W/2`` and ``cy = H/2 - 1``. The EGL
  (OpenGL) renderer samples true pixel centres: ``cx = (W - 1)/2``, ``cy = (H - 1)/2``.
  In both, ``fx = W / (2 tan(hfov/2))`` and ``fy = H / (2 tan(vfov/2))``; pybullet's FOV is
  the vertical one and ``tan(hfov/2) = aspect * tan(vfov/2)``, so ``fx == fy``.
"""

from __future__ import annotations

import functools
import math
import subprocess
import sys
from dataclasses import dataclass

import numpy as np

from momallm_pipeline.data import CameraIntrinsics, Pose2D
from momallm_pipeline.errors import UserError

SOFTWARE_GL = ("llvmpipe", "softpipe", "swrast", "software")


@dataclass(frozen=True)
class CameraSpec:
    """Head camera geometry. Lengths in metres, angles in degrees."""

    width: int = 128
    height: int = 128
    vfov_deg: float = 120.0
    near: float = 0.05  # render near plane; also the smallest valid depth
    far: float = 5.0  # depth beyond this is invalid (0)
    render_far: float = 30.0  # render far plane, so RGB shows what lies beyond `far`
    mount_height: float = 1.1  # optical centre above the floor
    pitch_deg: float = -10.0  # negative looks down
    forward_offset: float = 0.0  # optical centre ahead of the base centre

    def validate(self) -> None:
        if self.width < 8 or self.height < 8:
            raise UserError(f"simulator: camera resolution must be at least 8x8, got {self.width}x{self.height}")
        if not 10.0 <= self.vfov_deg <= 170.0:
            raise UserError(f"simulator.vfov_deg: camera vfov_deg must be in [10, 170], got {self.vfov_deg}")
        if not 0 < self.near < self.far <= self.render_far:
            raise UserError(f"simulator: camera planes need 0 < near < far <= render_far, got {self.near}, {self.far}, {self.render_far}")


def intrinsics(spec: CameraSpec, renderer: str) -> CameraIntrinsics:
    """Pinhole intrinsics that make back-projection exact for ``renderer`` (tiny | egl)."""
    f = spec.height / (2.0 * math.tan(math.radians(spec.vfov_deg) / 2.0))
    if renderer == "tiny":
        cx, cy = spec.width / 2.0, spec.height / 2.0 - 1.0
    else:
        cx, cy = (spec.width - 1) / 2.0, (spec.height - 1) / 2.0
    return CameraIntrinsics(width=spec.width, height=spec.height, fx=f, fy=f, cx=cx, cy=cy,
                            near=spec.near, far=spec.far)


def camera_to_world(pose: Pose2D, spec: CameraSpec) -> np.ndarray:
    """4x4 OpenCV camera -> world transform for a base at ``pose``."""
    cy_, sy_ = math.cos(pose.yaw), math.sin(pose.yaw)
    cp, sp = math.cos(math.radians(spec.pitch_deg)), math.sin(math.radians(spec.pitch_deg))
    forward = np.array([cy_ * cp, sy_ * cp, sp])
    right = np.array([sy_, -cy_, 0.0])
    down = np.cross(forward, right)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2] = right, down, forward
    m[:3, 3] = (pose.x + spec.forward_offset * cy_, pose.y + spec.forward_offset * sy_, spec.mount_height)
    return m


def view_matrix(c2w: np.ndarray) -> list[float]:
    """pybullet's column-major view matrix (world -> OpenGL eye frame) for ``c2w``."""
    gl_to_cv = np.diag([1.0, -1.0, -1.0, 1.0])
    world_to_gl = gl_to_cv @ np.linalg.inv(c2w)
    return world_to_gl.T.reshape(-1).tolist()


def projection_matrix(spec: CameraSpec) -> list[float]:
    """pybullet's column-major OpenGL projection for the spec's FOV and render planes."""
    n, f = spec.near, spec.render_far
    t = 1.0 / math.tan(math.radians(spec.vfov_deg) / 2.0)
    aspect = spec.width / spec.height
    proj = np.array([
        [t / aspect, 0.0, 0.0, 0.0],
        [0.0, t, 0.0, 0.0],
        [0.0, 0.0, (f + n) / (n - f), 2.0 * f * n / (n - f)],
        [0.0, 0.0, -1.0, 0.0],
    ])
    return proj.T.reshape(-1).tolist()


def linear_depth(buffer: np.ndarray, spec: CameraSpec) -> np.ndarray:
    """Metric z-depth from the depth buffer; no hit or beyond ``spec.far`` -> 0."""
    n, f = spec.near, spec.render_far
    d = np.asarray(buffer, dtype=np.float64)
    z = (f * n / (f - (f - n) * d)).astype(np.float32)
    z[(d >= 1.0) | (z > spec.far) | (z < n)] = 0.0
    return z


@dataclass
class RawFrame:
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres, 0 invalid
    body: np.ndarray  # (H, W) int32 pybullet body uid, -1 none


def render(client: int, spec: CameraSpec, c2w: np.ndarray, renderer: str) -> RawFrame:
    """Render one frame from ``c2w`` in pybullet client ``client``."""
    import pybullet as pb

    flag = pb.ER_TINY_RENDERER if renderer == "tiny" else pb.ER_BULLET_HARDWARE_OPENGL
    w, h, rgba, buf, seg = pb.getCameraImage(
        spec.width, spec.height, view_matrix(c2w), projection_matrix(spec),
        shadow=0, lightDirection=[0.4, 0.3, 1.0], renderer=flag, physicsClientId=client)
    rgba = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)
    depth = linear_depth(np.asarray(buf, dtype=np.float32).reshape(h, w), spec)
    body = np.asarray(seg, dtype=np.int32).reshape(h, w)
    return RawFrame(rgb=np.ascontiguousarray(rgba[..., :3]), depth=depth, body=body)


_PROBE = r"""
import pkgutil, pybullet as p
c = p.connect(p.DIRECT)
loader = pkgutil.get_loader("eglRenderer")
if loader is None:
    raise SystemExit(3)
if p.loadPlugin(loader.get_filename(), "_eglRendererPlugin") < 0:
    raise SystemExit(4)
s = p.createVisualShape(p.GEOM_BOX, halfExtents=[0.2, 0.2, 0.2])
p.createMultiBody(0, -1, s, basePosition=[1, 0, 0])
w, h, rgb, d, seg = p.getCameraImage(16, 16, p.computeViewMatrix([0, 0, 0], [1, 0, 0], [0, 0, 1]),
                                     p.computeProjectionMatrixFOV(60, 1, 0.1, 10),
                                     renderer=p.ER_BULLET_HARDWARE_OPENGL)
import numpy as np
raise SystemExit(0 if (np.asarray(seg) == 0).any() else 5)
"""


@functools.lru_cache(maxsize=1)
def probe_egl(timeout: float = 60.0) -> tuple[bool, str]:
    """Whether the EGL renderer plugin loads and renders, tried in a child process (a
    failed load can kill the process that tries it). Returns (works, GL renderer name)."""
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return False, f"probe failed: {exc}"
    gl = next((line.split("=", 1)[1].strip() for line in proc.stdout.splitlines()
               if line.startswith("GL_RENDERER=")), "unknown")
    if proc.returncode != 0:
        return False, f"probe exit code {proc.returncode}"
    return True, gl


def load_egl(client: int) -> None:
    """Load the EGL renderer plugin into ``client`` (call only after ``probe_egl`` passed)."""
    import pkgutil

    import pybullet as pb

    loader = pkgutil.get_loader("eglRenderer")
    if loader is None or pb.loadPlugin(loader.get_filename(), "_eglRendererPlugin", physicsClientId=client) < 0:
        raise RuntimeError("simulator.renderer=egl: the eglRenderer plugin failed to load")


def choose_renderer(requested: str) -> tuple[str, str]:
    """Resolve ``tiny | egl | auto`` to the renderer to use, with a reason. ``auto`` takes
    EGL only on a hardware GL driver: on software GL (llvmpipe) it measured slower than
    TinyRenderer here (61 vs 263 fps at 128 px)."""
    if requested == "tiny":
        return "tiny", "requested"
    if requested not in ("egl", "auto"):
        raise UserError(f"simulator.renderer: expected tiny, egl or auto, got {requested!r}")
    ok, gl = probe_egl()
    if requested == "egl":
        if not ok:
            raise UserError(f"simulator.renderer=egl: the EGL renderer is unavailable ({gl}); use renderer=tiny")
        return "egl", f"requested, GL renderer {gl}"
    if ok and not any(s in gl.lower() for s in SOFTWARE_GL):
        return "egl", f"auto: hardware GL renderer {gl}"
    return "tiny", f"auto: EGL {'is software GL (' + gl + ')' if ok else 'unavailable (' + gl + ')'}"
