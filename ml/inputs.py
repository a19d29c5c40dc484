"""The model inputs by ``--input`` kind, and the one a finished run records."""

from __future__ import annotations

from datagen.errors import ParameterError
from ml.data import SpectrogramTransform
from ml.order_input import OrderSpectrogramTransform
from ml.sync_input import SynchronousSpectrogramTransform

__all__ = ["INPUTS", "Transform", "transform_from_run"]

Transform = SpectrogramTransform | OrderSpectrogramTransform | SynchronousSpectrogramTransform
"""Any model input transform."""

INPUTS = {"time": SpectrogramTransform, "order": OrderSpectrogramTransform,
          "synchronous": SynchronousSpectrogramTransform}
"""Transform class per ``--input`` kind."""


def transform_from_run(info: dict) -> Transform:
    """The transform a ``run.json`` document records (runs without ``input`` are ``time``)."""
    kind = info.get("input", "time")
    if kind not in INPUTS:
        raise ParameterError("input", kind, f"one of {list(INPUTS)}")
    return INPUTS[kind](**info["transform"])
