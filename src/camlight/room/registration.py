"""Orientation from video alone: each frame's rotation relative to the first (the home pose),
for a webcam pivoting in place (docs/room-capture.md).

Model. With pure rotation, a world direction seen at camera ray r_i in frame i is seen at
r_j = R_ji r_i in frame j, whatever the scene's depth; rays come from the known intrinsics of
`Camera` (any model, mirrored feeds included), so there is no homography to decompose and a
wide or equidistant camera works the same way. world_from_camera of frame i is R_i, R_0 = I.

Method (a keyframe tracker with loop closure, after the rotation-only mosaicking of Szeliski
and Shum 1997, "Creating full view panoramic image mosaics and environment maps"):

1. Track corners (Shi-Tomasi) of the current keyframe from frame to frame with pyramidal
   Lucas-Kanade on a downscaled grey frame, checked forward and backward.
2. Fit keyframe_from_frame to the tracked rays with RANSAC over minimal two-ray rotations and
   a weighted Kabsch (SVD) refit on the inliers. A frame with too few inliers, or too small an
   inlier fraction, is *skipped* (counted, never stitched): blur, a blank wall, a hand in front.
3. When too few tracks survive, the frame becomes a keyframe: fresh corners, and ORB features
   for matching. Each new keyframe is matched (ORB, Hamming, ratio test, the same RANSAC)
   against the older keyframes whose optical axes lie near its own - the first frame when the
   camera comes home - and every accepted match is one more edge of the keyframe graph.
4. Rotation averaging over the graph (Gauss-Newton on so(3), the home keyframe fixed, edges
   weighted by their inliers; an edge that disagrees with the rest by more than a few degrees
   is dropped as a false match) closes the drift; a frame's rotation is its keyframe's
   times its own measured keyframe_from_frame.
5. After a skipped stretch, tracking restarts by matching the frame's ORB features against the
   keyframes near the last pose (and then all of them).

Shapes: rays (..., 3) unit vectors in the camera frame (docs/conventions.md: a camera at the
home pose is the world frame, looking along +z); rotations (3, 3) float64.

The tracker is split by concern into private modules: rotation maths
(camlight.room._rotations), photometric alignment (camlight.room._photometric), the keyframe
graph and loop closure (camlight.room._keyframes) and the tracker itself
(camlight.room._tracker); this module is their public home, every name importable from it.
"""

from __future__ import annotations

from ._keyframes import _LK, _Edge, _Keyframe, _KeyframeGraph
from ._photometric import (_CLIP_TRACK, _LINEAR_LUT, PhotometricAligner, PhotometricFit,
                          _AlignState, vignetting_falloff)
from ._rotations import (angle_between_rad, interpolate_rotation, kabsch_rotation,
                         ransac_rotation, rotation_exp, rotation_log)
from ._tracker import (_HIGH_PASS_GAIN, _LOG_LUT, _MIN_CORNER_EIGEN, FrameRegistration,
                      RegistrationOptions, RotationTracker)

__all__ = [
    "FrameRegistration",
    "PhotometricAligner",
    "PhotometricFit",
    "RegistrationOptions",
    "RotationTracker",
    "angle_between_rad",
    "interpolate_rotation",
    "kabsch_rotation",
    "ransac_rotation",
    "rotation_exp",
    "rotation_log",
    "vignetting_falloff",
]


