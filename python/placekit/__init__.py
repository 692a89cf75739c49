"""placekit: where am I? Place categorization and recognition for mobile robots.

The Python face of the placekit library: descriptors of numpy images, training, model files,
a streaming classifier with both temporal integrators (the VPC Bayes filter and the Temporal
Bag-of-Words window), and evaluation reports as dicts. Settings are the command line's flags
as keyword arguments, underscores for dashes (``codebook="som:15x15"``,
``integrate="window:50"``, ``gist_orientations=[6, 6, 6, 6]``, ``C=100``), so that a model
trained here and one trained by ``placekit train`` with the same flags are the same bytes.
Heavy work runs with the GIL released. Errors are :class:`PlacekitError`, with the library's
message (the file and the problem).

>>> import numpy as np, placekit
>>> model = placekit.train("../shared/data/rooms6", classes=["bedroom", "kitchen"])
>>> stream = model.stream(integrate="window:50")
>>> stream.push(np.zeros((240, 320), np.uint8))["filtered"]
'bedroom'
"""

from ._placekit import (
    FusedStream,
    LabelledMap,
    Model,
    PlacekitError,
    Stream,
    __version__,
    describe,
    exploratory,
    label_map,
    leave_one_group_out,
    load,
    random_splits,
    read_image,
    sequence_pairs,
    train,
    train_scans,
)

__all__ = [
    "FusedStream",
    "LabelledMap",
    "Model",
    "PlacekitError",
    "Stream",
    "__version__",
    "describe",
    "exploratory",
    "label_map",
    "leave_one_group_out",
    "load",
    "random_splits",
    "read_image",
    "sequence_pairs",
    "train",
    "train_scans",
]
