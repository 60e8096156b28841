#!/usr/bin/python3
"""Load a `tof dataset` folder for training (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/load_dataset.py out/dataset

Prints every item's raw frames and depth shapes; with PyTorch installed, wraps the same
Dataset in a DataLoader (tof.Dataset follows the __len__/__getitem__ protocol and never
imports torch itself).
"""
import sys

import numpy as np

import tof

ds = tof.Dataset(sys.argv[1] if len(sys.argv) > 1 else "out/dataset", arrays=["frames", "depth_gt"])
print(ds)
for item in ds:
    frames, depth = item["frames"], item["depth_gt"]
    print("%s: frames %s %s, depth %s, valid depth %.0f %%" % (
        item["meta"]["name"], frames.shape, frames.dtype, depth.shape, 100 * np.mean(depth > 0)))

try:
    import torch
    from torch.utils.data import DataLoader
except ImportError:
    print("(PyTorch not installed: DataLoader part skipped)")
else:
    def collate(items):
        return {k: torch.stack([torch.from_numpy(np.array(it[k])) for it in items]) for k in ("frames", "depth_gt")}

    for batch in DataLoader(ds, batch_size=2, collate_fn=collate):
        print("batch:", {k: tuple(v.shape) for k, v in batch.items()})
