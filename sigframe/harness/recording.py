"""Episode recordings for the Rerun viewer (``sigframe run ... --rerun FILE.rrd``).

Two views on the ``sim_time`` timeline:

- ``camera/``: the RGB frame (JPEG) with the spotted text quadrilaterals and
  their OCR strings, and the depth image (millimetres, subsampled);
- ``map/``: the occupancy grid (PNG, every ``map_period_s``) in its own pixel
  frame, north up, with LiDAR hits, the trajectory, frontiers, viewpoints, the
  planned path, the goal, the venue-map subgoal and the signage map on top.

Recognitions go to ``events`` as text (with the scorer's verdict when the
episode has ground truth). The recorder is an episode observer: pass it to
``Episode(cfg, observers=[...])`` (``sigframe run --rerun`` does). Open a file
with ``rerun FILE.rrd``.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ..errors import ConfigError
from ..hookspecs import hookimpl
from ..mapping import FREE, OCCUPIED

TRAIL_PIECE = 100  # trajectory points per logged line strip


class RerunRecorder:
    """Writes one episode to an .rrd file, one :meth:`step` per agent step.

    ``scorer``: an :class:`~sigframe.harness.scoring.EpisodeScorer` observing the
    same episode, whose verdicts label the recognition events."""

    def __init__(
        self,
        path: Path,
        application_id: str = "sigframe",
        map_period_s: float = 5.0,
        depth_stride: int = 4,
        lidar_stride: int = 4,
        scorer=None,
    ) -> None:
        try:
            import rerun as rr
        except ImportError:
            raise ConfigError("--rerun needs the Rerun SDK: pip install 'sigframe[rerun]'") from None
        self.rr = rr
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream(application_id)
        self.rec.save(self.path)
        self.map_period_s = map_period_s
        self.depth_stride = depth_stride
        self.lidar_stride = lidar_stride
        self._last_map = -1e9
        self._trail: list[tuple[float, float]] = []
        self.scorer = scorer

    @hookimpl(trylast=True)  # after the scorer has judged this step's recognitions
    def sigframe_episode_step(self, episode, step) -> None:
        truth = episode.truth
        trail_xy = (
            (truth.true_pose().x, truth.true_pose().y) if truth is not None else (step.obs.pose.x, step.obs.pose.y)
        )
        for r in step.recognitions:
            right = self.scorer.is_right(r) if self.scorer is not None else None
            what = "placed at another sign" if r.regrounded else "recognised"
            self.event(step.t, f"{what} {r.name} ({r.score:.2f})" + (", WRONG" if right is False else ""))
        if step.stop is None:
            self.step(
                step.t,
                step.obs,
                step.regions,
                episode.agent.grid,
                step.frontiers,
                step.candidate_viewpoints,
                step.path,
                step.goal,
                step.subgoal,
                episode.agent.signage,
                trail_xy,
            )

    @hookimpl
    def sigframe_episode_end(self, episode, metrics) -> None:
        self.close()

    # grid pixels, north up: u = column, v = rows - 1 - row
    @staticmethod
    def _px(grid, xy) -> np.ndarray:
        xy = np.asarray(xy, float).reshape(-1, 2)
        u = (xy[:, 0] - grid.origin[0]) / grid.resolution
        v = grid.shape[0] - (xy[:, 1] - grid.origin[1]) / grid.resolution
        return np.stack([u, v], axis=1)

    def step(self, t: float, obs, regions, grid, frontiers, viewpoints, path, goal, subgoal, signage, trail_xy) -> None:
        rr, rec = self.rr, self.rec
        rec.set_time("sim_time", duration=float(t))
        if obs.rgb is not None:
            rec.log("camera/rgb", rr.Image(obs.rgb).compress(jpeg_quality=80))
            if regions is not None:
                quads = [np.vstack([r.quad, r.quad[:1]]).astype(np.float32) for r in regions]
                rec.log(
                    "camera/rgb/text",
                    rr.LineStrips2D(quads, labels=[f"{r.text} ({r.score:.2f})" for r in regions], colors=[255, 200, 0])
                    if quads
                    else rr.Clear(recursive=False),
                )
        if obs.depth is not None:
            d = obs.depth[:: self.depth_stride, :: self.depth_stride]
            mm = np.where(np.isfinite(d), np.clip(d * 1000.0, 0, 65535), 0).astype(np.uint16)
            rec.log("camera/depth", rr.DepthImage(mm, meter=1000.0))
        if grid is None:
            return
        if t - self._last_map >= self.map_period_s:
            self._last_map = t
            state = np.flipud(grid.state())
            img = np.full(state.shape, 128, np.uint8)
            img[state == FREE] = 255
            img[state == OCCUPIED] = 0
            ok, png = cv2.imencode(".png", img)
            if ok:
                rec.log(
                    "map/occupancy", rr.EncodedImage(contents=png.tobytes(), media_type="image/png", draw_order=-10.0)
                )
        if obs.lidar_points is not None and len(obs.lidar_points):
            T = obs.world_T_lidar
            pts = obs.lidar_points[:: self.lidar_stride].astype(np.float64) @ T[:3, :3].T + T[:3, 3]
            pts = pts[np.isfinite(pts).all(axis=1)]
            rec.log("map/lidar", rr.Points2D(self._px(grid, pts[:, :2]), radii=0.8, colors=[230, 60, 60]))
        # the trail in pieces of TRAIL_PIECE points: each step re-logs only the last piece, so the
        # file grows linearly with the episode, not with its square
        self._trail.append(trail_xy)
        piece = (len(self._trail) - 1) // TRAIL_PIECE
        points = self._trail[max(0, piece * TRAIL_PIECE - 1) :]  # from the previous piece's last point: no gaps
        rec.log(f"map/trajectory/{piece}", rr.LineStrips2D([self._px(grid, points)], colors=[200, 30, 30]))
        rec.log(
            "map/robot",
            rr.Points2D(
                self._px(grid, [(obs.pose.x, obs.pose.y)]), radii=4, colors=[30, 160, 30], labels=["robot (odometry)"]
            ),
        )
        rec.log(
            "map/frontiers",
            rr.Points2D(
                self._px(grid, [f.xy for f in frontiers]) if frontiers else np.zeros((0, 2)),
                radii=3,
                colors=[150, 80, 200],
            ),
        )
        rec.log(
            "map/viewpoints",
            rr.Points2D(
                self._px(grid, [(v.pose.x, v.pose.y) for v in viewpoints]) if viewpoints else np.zeros((0, 2)),
                radii=3,
                colors=[20, 180, 200],
                labels=[f"{v.score:.2f}" for v in viewpoints],
            ),
        )
        rec.log(
            "map/path",
            rr.LineStrips2D([self._px(grid, path)], colors=[40, 90, 220]) if path else rr.Clear(recursive=False),
        )
        rec.log(
            "map/goal",
            rr.Points2D(self._px(grid, [goal.xy]), radii=5, colors=[255, 140, 0], labels=[goal.kind])
            if goal is not None
            else rr.Clear(recursive=False),
        )
        rec.log(
            "map/subgoal",
            rr.Points2D(self._px(grid, [subgoal]), radii=5, colors=[255, 0, 160], labels=["next landmark"])
            if subgoal is not None
            else rr.Clear(recursive=False),
        )
        entries = list(signage.entries.values())
        if entries:
            rec.log(
                "map/signage",
                rr.Points2D(
                    self._px(grid, [e.centroid[:2] for e in entries]),
                    radii=4,
                    colors=[20, 140, 20],
                    labels=[f"{e.name} {e.score:.2f}" for e in entries],
                ),
            )

    def event(self, t: float, text: str) -> None:
        self.rec.set_time("sim_time", duration=float(t))
        self.rec.log("events", self.rr.TextLog(text))

    def close(self) -> None:
        self.rec.flush()
