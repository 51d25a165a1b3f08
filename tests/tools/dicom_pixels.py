#!/usr/bin/python3
"""The second reader of the DICOM tests: pydicom's own decoding of one image file.

usage: dicom_pixels.py IN.dcm OUT.f32
Writes the pixels as float32 little endian, row by row, as stored * RescaleSlope + RescaleIntercept (pydicom's
pixel_array: its own decoders for uncompressed, big endian, deflate and RLE data). Exit 3 when pydicom or
numpy is missing or pydicom cannot decode the file, so the test can skip rather than pass.
"""
import sys

try:
    import numpy as np
    import pydicom
except ImportError:
    sys.exit(3)

ds = pydicom.dcmread(sys.argv[1], force=True)
try:
    pixels = ds.pixel_array
except Exception as e:  # no handler for this transfer syntax
    print(e, file=sys.stderr)
    sys.exit(3)
slope = float(ds.get("RescaleSlope", 1.0))
intercept = float(ds.get("RescaleIntercept", 0.0))
values = (pixels.astype(np.float64) * slope + intercept).astype("<f4")
values.tofile(sys.argv[2])
