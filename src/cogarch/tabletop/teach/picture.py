"""What the person sees: the head camera's image with the toy the robot chose outlined."""

from __future__ import annotations

import base64

import cv2
import numpy as np

__all__ = ["SCALE", "jpeg_data_url", "outlined"]

SCALE = 2  # the 320 x 240 head camera is shown at twice its size
_OUTLINE = (255, 200, 0)  # RGB: amber, seen on the desk and on every toy's colours
_MARGIN = 3


def outlined(rgb: np.ndarray, box: tuple[int, int, int, int] | None) -> np.ndarray:
    """``rgb`` (H, W, 3) scaled by :data:`SCALE`, with ``box`` (row0, col0, row1, col1,
    exclusive, in the camera's pixels) drawn around; no box, no outline."""
    image = cv2.resize(
        np.ascontiguousarray(rgb, dtype=np.uint8),
        None,
        fx=SCALE,
        fy=SCALE,
        interpolation=cv2.INTER_LINEAR,
    )
    if box is not None:
        r0, c0, r1, c1 = (v * SCALE for v in box)
        h, w = image.shape[:2]
        top_left = (max(c0 - _MARGIN, 0), max(r0 - _MARGIN, 0))
        bottom_right = (min(c1 + _MARGIN, w - 1), min(r1 + _MARGIN, h - 1))
        cv2.rectangle(image, top_left, bottom_right, _OUTLINE, thickness=3)
    return image


def jpeg_data_url(rgb: np.ndarray, quality: int = 90) -> str:
    """An RGB image as a ``data:image/jpeg;base64,...`` URL (for an <img> of the page)."""
    ok, encoded = cv2.imencode(
        ".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality]
    )
    if not ok:
        raise RuntimeError("OpenCV could not encode the camera image as JPEG")
    return "data:image/jpeg;base64," + base64.b64encode(encoded.tobytes()).decode("ascii")
