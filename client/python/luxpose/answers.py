"""Answers as small immutable values: Prediction, RobotPosition, FrameAnswer, Marker.

Each is built from the answer's proto (kept as ``.proto`` for any field not copied
here). Lengths are mm in the camera's frame unless in RobotPosition; light in lux.
Frozen dataclasses: safe to share between threads.
"""

from dataclasses import dataclass, field
from typing import Any, Optional, Tuple


@dataclass(frozen=True)
class RobotPosition:
    """The corrected position in the robot's frame (the camera has extrinsics)."""
    x_mm: float
    y_mm: float
    z_mm: float
    covariance_mm2: Tuple[float, ...]  # row-major 3x3
    extrinsics_id: int


@dataclass(frozen=True)
class Prediction:
    """A corrected position. ``z_lo_mm``/``z_hi_mm`` bound z at ``confidence`` (both 0
    and confidence 0 when the version gives no interval). x and y not corrected
    (x_corrected False) lie on the measured ray: x/z and y/z are the measured ones."""
    x_mm: float
    y_mm: float
    z_mm: float
    z_lo_mm: float
    z_hi_mm: float
    z_sd_mm: float
    confidence: float
    range: int
    version: int
    extrapolated: bool
    x_corrected: bool
    y_corrected: bool
    filtered: bool
    measured_x_mm: float
    measured_y_mm: float
    measured_z_mm: float
    lux: float
    sequence: int
    robot: Optional[RobotPosition]
    proto: Any = field(repr=False, compare=False)

    @property
    def has_interval(self):
        return self.confidence > 0

    @classmethod
    def from_proto(cls, p):
        robot = None
        if p.HasField("robot_x_mm"):
            robot = RobotPosition(p.robot_x_mm, p.robot_y_mm, p.robot_z_mm,
                                  tuple(p.robot_covariance_mm2), p.extrinsics_id)
        m = p.measured
        return cls(x_mm=p.x_mm, y_mm=p.y_mm, z_mm=p.z_mm, z_lo_mm=p.z_lo_mm,
                   z_hi_mm=p.z_hi_mm, z_sd_mm=p.z_sd_mm, confidence=p.confidence,
                   range=p.range, version=p.version, extrapolated=p.extrapolated,
                   x_corrected=p.x_corrected, y_corrected=p.y_corrected,
                   filtered=p.filtered, measured_x_mm=m.x_mm, measured_y_mm=m.y_mm,
                   measured_z_mm=m.z_mm, lux=m.lux, sequence=p.sequence, robot=robot,
                   proto=p)


@dataclass(frozen=True)
class Marker:
    """One tracked marker found in a frame, with its corrected position."""
    id: int
    side_px: float
    reprojection_px: float
    prediction: Prediction
    proto: Any = field(repr=False, compare=False)


@dataclass(frozen=True)
class FrameAnswer:
    """PredictFrame's answer: ``found`` False when no tracked marker was in the frame
    (then ``markers`` is empty: there is no position to use)."""
    found: bool
    rejected_candidates: int
    markers: Tuple[Marker, ...]
    proto: Any = field(repr=False, compare=False)

    @classmethod
    def from_proto(cls, r):
        markers = tuple(
            Marker(m.detection.id, m.detection.side_px, m.detection.reprojection_px,
                   Prediction.from_proto(m.prediction), m)
            for m in r.markers)
        return cls(r.found, r.rejected_candidates, markers, r)
