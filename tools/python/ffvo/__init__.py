"""FFVO: monocular driving video in, camera poses and a 3-D map out (docs/python.md).

    import ffvo
    pipe = ffvo.Pipeline("models/ffvo_small_int8.ffvo", "out/py/chunks")
    for i, frame in enumerate(frames):          # (H, W, 3) uint8 RGB
        pipe.push(frame, timestamp=i / 10)
    poses = pipe.finish()["poses"]              # (N, 4, 4) camera-to-world

The compiled part is ffvo._ffvo (pybind11, over the C++ ffvo::Pipeline and ffvo::model::Model).
"""

from ._ffvo import Error, Model, Pipeline, __version__, read_image

# Tracebacks say ffvo.Error, not ffvo._ffvo.Error.
for _name in ("Error", "Model", "Pipeline"):
    globals()[_name].__module__ = __name__
del _name

__all__ = ["Error", "Model", "Pipeline", "read_image", "__version__"]
