#!/usr/bin/env python3
"""Writes tests/data/malformed_volumes/: small INR, NRRD and MetaImage files that every reader must refuse
with an IoError naming the file (tests/engine/volume_io_test.cpp), and seeds for the volume fuzzer.

Each file breaks one thing: truncated data, sizes that are zero, negative or overflow, declared sizes the
file cannot hold, unknown types, NaN spacing, missing keys, random bytes, corrupt gzip, gzip bombs.
Deterministic (fixed seeds), so the corpus only changes when this script does.

usage: scripts/make_malformed_volumes.py [OUTPUT_DIR]   (default: tests/data/malformed_volumes)
"""
import gzip
import os
import random
import shutil
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_OUT = os.path.join(HERE, "..", "tests", "data", "malformed_volumes")


def inr_header(lines):
    """An INR header: the magic, KEY=VALUE lines, padded with newlines to 256 bytes, ending in ##}."""
    text = "#INRIMAGE-4#{\n" + "".join(l + "\n" for l in lines)
    size = (len(text) + 4 + 255) // 256 * 256
    return (text + "\n" * (size - 4 - len(text)) + "##}\n").encode()


INR_OK = ["XDIM=4", "YDIM=4", "ZDIM=4", "VDIM=1", "TYPE=float", "PIXSIZE=32 bits", "CPU=decm",
          "VX=1", "VY=1", "VZ=1"]


def inr_with(**changes):
    lines = []
    for l in INR_OK:
        key = l.split("=")[0]
        if key in changes:
            if changes[key] is not None:
                lines.append(key + "=" + changes[key])
        else:
            lines.append(l)
    return inr_header(lines)


def floats(n, value=1.0):
    return struct.pack("<%df" % n, *([value] * n))


def ramp(n):
    """n distinct floats: they deflate poorly, so half of the compressed stream is half of the data at most."""
    return struct.pack("<%df" % n, *[0.37 * i for i in range(n)])


def half(data):
    return data[: len(data) // 2]


def nrrd(fields, data=b"", blank=True):
    text = "NRRD0004\n" + "".join(f + "\n" for f in fields) + ("\n" if blank else "")
    return text.encode() + data


NRRD_OK = ["type: float", "dimension: 3", "sizes: 4 4 4", "spacings: 1 1 1", "endian: little", "encoding: raw"]


def nrrd_with(**changes):
    out = []
    for f in NRRD_OK:
        key = f.split(":")[0]
        if key in changes:
            if changes[key] is not None:
                out.append(key + ": " + changes[key])
        else:
            out.append(f)
    for key, value in changes.items():
        if value is not None and not any(f.split(":")[0] == key for f in NRRD_OK):
            out.append(key.replace("_", " ") + ": " + value)
    return out


META_OK = [("ObjectType", "Image"), ("NDims", "3"), ("BinaryData", "True"), ("BinaryDataByteOrderMSB", "False"),
           ("ElementSpacing", "1 1 1"), ("DimSize", "4 4 4"), ("ElementType", "MET_FLOAT"),
           ("ElementDataFile", "LOCAL")]


def meta_with(data=b"", **changes):
    lines = []
    for key, value in META_OK:
        if key in changes:
            if changes[key] is not None:
                lines.append("%s = %s" % (key, changes[key]))
        else:
            lines.append("%s = %s" % (key, value))
    for key, value in changes.items():
        if value is not None and not any(k == key for k, _ in META_OK):
            lines.insert(len(lines) - 1, "%s = %s" % (key, value))  # before ElementDataFile, which ends the header
    return ("\n".join(lines) + "\n").encode() + data


def bomb(n_bytes):
    """n_bytes of zeros, deflated: about 1000 times smaller than it claims."""
    c = zlib.compressobj(9, zlib.DEFLATED, 31)  # gzip wrapper
    out = c.compress(b"\0" * n_bytes)
    return out + c.flush()


def main():
    out = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else DEFAULT_OUT)
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(out)
    rng = random.Random(20240607)
    files = {}
    big = 1024 * 1024 * 1024  # 1024^3 voxels: within the 2^31 limit, far beyond the file

    # --- INR
    files["inr_empty.inr"] = b""
    files["inr_truncated.inr"] = inr_with() + floats(10)
    files["inr_declares_more_than_file.inr"] = inr_with(XDIM="1024", YDIM="1024", ZDIM="1024") + floats(64)
    files["inr_size_overflow.inr"] = inr_with(XDIM="4000000000", YDIM="4000000000", ZDIM="4000000000") + floats(64)
    files["inr_product_overflow.inr"] = inr_with(XDIM="2000000", YDIM="2000000", ZDIM="2000000") + floats(64)
    files["inr_zero_size.inr"] = inr_with(XDIM="0") + floats(64)
    files["inr_negative_size.inr"] = inr_with(YDIM="-4") + floats(64)
    files["inr_not_a_number_size.inr"] = inr_with(ZDIM="four") + floats(64)
    files["inr_unknown_type.inr"] = inr_with(TYPE="complex") + floats(64)
    files["inr_bad_pixsize.inr"] = inr_with(PIXSIZE="16 bits") + floats(64)
    files["inr_unknown_cpu.inr"] = inr_with(CPU="vax") + floats(64)
    files["inr_nan_spacing.inr"] = inr_with(VX="nan") + floats(64)
    files["inr_negative_spacing.inr"] = inr_with(VY="-1") + floats(64)
    files["inr_zero_spacing.inr"] = inr_with(VZ="0") + floats(64)
    files["inr_missing_xdim.inr"] = inr_with(XDIM=None) + floats(64)
    files["inr_missing_type.inr"] = inr_with(TYPE=None) + floats(64)
    files["inr_vector_image.inr"] = inr_with(VDIM="3") + floats(192)
    files["inr_no_terminator.inr"] = b"#INRIMAGE-4#{\nXDIM=4\nYDIM=4\n" + b"\n" * 300 + floats(64)
    files["inr_header_not_256.inr"] = (b"#INRIMAGE-4#{\nXDIM=4\nYDIM=4\nZDIM=4\nTYPE=float\nPIXSIZE=32 bits\n##}\n" +
                                       floats(64))
    files["inr_bad_magic.inr"] = inr_with().replace(b"#INRIMAGE-4#{", b"#INRIMAGE-5#{") + floats(64)
    files["inr_random_bytes.inr"] = bytes(rng.randrange(256) for _ in range(2048))
    files["inr_gzip_bomb.inr.gz"] = bomb(len(inr_with(XDIM="1024", YDIM="1024", ZDIM="1024")) + (1 << 20))
    # The bomb above is zeros only (no header); a real one: a valid header that claims 4 GiB of floats.
    c = zlib.compressobj(9, zlib.DEFLATED, 31)
    files["inr_gzip_bomb_header.inr.gz"] = (c.compress(inr_with(XDIM="1024", YDIM="1024", ZDIM="1024") +
                                                       b"\0" * (4 << 20)) + c.flush())
    good_gz = gzip.compress(inr_with() + ramp(64), mtime=0)
    files["inr_gzip_truncated.inr.gz"] = half(good_gz)
    files["inr_gzip_corrupt.inr.gz"] = good_gz[:10] + bytes(rng.randrange(256) for _ in range(200))

    # --- NRRD
    files["nrrd_empty.nrrd"] = b""
    files["nrrd_bad_magic.nrrd"] = b"NRRDXXXX\n" + b"\n".join(f.encode() for f in NRRD_OK) + b"\n\n" + floats(64)
    files["nrrd_truncated.nrrd"] = nrrd(NRRD_OK, floats(10))
    files["nrrd_declares_more_than_file.nrrd"] = nrrd(nrrd_with(sizes="1024 1024 1024"), floats(64))
    files["nrrd_size_overflow.nrrd"] = nrrd(nrrd_with(sizes="18446744073709551615 2 2"), floats(64))
    files["nrrd_product_overflow.nrrd"] = nrrd(nrrd_with(sizes="3000000 3000000 3000000"), floats(64))
    files["nrrd_zero_size.nrrd"] = nrrd(nrrd_with(sizes="4 0 4"), floats(64))
    files["nrrd_negative_size.nrrd"] = nrrd(nrrd_with(sizes="4 4 -4"), floats(64))
    files["nrrd_two_sizes.nrrd"] = nrrd(nrrd_with(sizes="4 4"), floats(64))
    files["nrrd_unknown_type.nrrd"] = nrrd(nrrd_with(type="quaternion"), floats(64))
    files["nrrd_block_type.nrrd"] = nrrd(nrrd_with(type="block"), floats(64))
    files["nrrd_nan_spacing.nrrd"] = nrrd(nrrd_with(spacings="nan 1 1"), floats(64))
    files["nrrd_zero_spacing.nrrd"] = nrrd(nrrd_with(spacings="1 0 1"), floats(64))
    files["nrrd_zero_direction.nrrd"] = nrrd(nrrd_with(spacings=None, space_directions="(0,0,0) (0,1,0) (0,0,1)"),
                                             floats(64))
    files["nrrd_nan_direction.nrrd"] = nrrd(nrrd_with(spacings=None, space_directions="(nan,0,0) (0,1,0) (0,0,1)"),
                                            floats(64))
    files["nrrd_bad_direction.nrrd"] = nrrd(nrrd_with(spacings=None, space_directions="(1,0 (0,1,0) (0,0,1)"),
                                            floats(64))
    files["nrrd_missing_sizes.nrrd"] = nrrd(nrrd_with(sizes=None), floats(64))
    files["nrrd_missing_type.nrrd"] = nrrd(nrrd_with(type=None), floats(64))
    files["nrrd_missing_encoding.nrrd"] = nrrd(nrrd_with(encoding=None), floats(64))
    files["nrrd_missing_endian.nrrd"] = nrrd(nrrd_with(type="short", endian=None), b"\0" * 128)
    files["nrrd_dimension4.nrrd"] = nrrd(nrrd_with(dimension="4", sizes="1 4 4 4"), floats(64))
    files["nrrd_unsupported_encoding.nrrd"] = nrrd(nrrd_with(encoding="bzip2"), floats(64))
    files["nrrd_header_without_data.nrrd"] = nrrd(NRRD_OK, blank=False)
    files["nrrd_ascii_truncated.nrrd"] = nrrd(nrrd_with(encoding="ascii"), b"1 2 3 4 5\n")
    files["nrrd_ascii_not_numbers.nrrd"] = nrrd(nrrd_with(encoding="ascii"), b"x " * 64)
    files["nrrd_byte_skip_past_end.nrrd"] = nrrd(nrrd_with(byte_skip="100000"), floats(64))
    files["nrrd_line_skip_past_end.nrrd"] = nrrd(nrrd_with(line_skip="100000"), floats(64))
    files["nrrd_gzip_bomb.nrrd"] = nrrd(nrrd_with(sizes="1024 1024 1024", encoding="gzip"), bomb(4 << 20))
    files["nrrd_gzip_truncated.nrrd"] = nrrd(nrrd_with(encoding="gzip"), half(gzip.compress(ramp(64), mtime=0)))
    files["nrrd_gzip_corrupt.nrrd"] = nrrd(nrrd_with(encoding="gzip"),
                                           b"\x1f\x8b\x08\x00" + bytes(rng.randrange(256) for _ in range(200)))
    files["nrrd_missing_data_file.nhdr"] = nrrd(nrrd_with(data_file="does_not_exist.raw"), blank=False)
    files["nrrd_data_file_truncated.nhdr"] = nrrd(nrrd_with(data_file="nrrd_data_file_truncated.raw"), blank=False)
    files["nrrd_data_file_truncated.raw"] = floats(10)
    files["nrrd_data_file_list.nhdr"] = nrrd(nrrd_with(data_file="LIST"), b"a.raw\nb.raw\n", blank=False)
    files["nrrd_random_bytes.nrrd"] = b"NRRD0004\n" + bytes(rng.randrange(256) for _ in range(2048))

    # --- MetaImage
    files["mha_empty.mha"] = b""
    files["mha_truncated.mha"] = meta_with(floats(10))
    files["mha_declares_more_than_file.mha"] = meta_with(floats(64), DimSize="1024 1024 1024")
    files["mha_size_overflow.mha"] = meta_with(floats(64), DimSize="99999999999999999999 2 2")
    files["mha_product_overflow.mha"] = meta_with(floats(64), DimSize="3000000 3000000 3000000")
    files["mha_zero_size.mha"] = meta_with(floats(64), DimSize="0 4 4")
    files["mha_negative_size.mha"] = meta_with(floats(64), DimSize="4 -4 4")
    files["mha_unknown_type.mha"] = meta_with(floats(64), ElementType="MET_COMPLEX")
    files["mha_nan_spacing.mha"] = meta_with(floats(64), ElementSpacing="1 nan 1")
    files["mha_negative_spacing.mha"] = meta_with(floats(64), ElementSpacing="1 1 -2")
    files["mha_short_spacing.mha"] = meta_with(floats(64), ElementSpacing="1 1")
    files["mha_missing_dimsize.mha"] = meta_with(floats(64), DimSize=None)
    files["mha_missing_type.mha"] = meta_with(floats(64), ElementType=None)
    files["mha_missing_data_file_key.mha"] = meta_with(floats(64), ElementDataFile=None)
    files["mha_ndims2.mha"] = meta_with(floats(16), NDims="2", DimSize="4 4")
    files["mha_not_image.mha"] = meta_with(floats(64), ObjectType="Mesh")
    files["mha_two_channels.mha"] = meta_with(floats(128), ElementNumberOfChannels="2")
    files["mha_compressed_bomb.mha"] = meta_with(zlib.compress(b"\0" * (4 << 20), 9), DimSize="1024 1024 1024",
                                                 CompressedData="True")
    files["mha_compressed_corrupt.mha"] = meta_with(b"\x78\x9c" + bytes(rng.randrange(256) for _ in range(200)),
                                                    CompressedData="True")
    files["mha_compressed_truncated.mha"] = meta_with(half(zlib.compress(ramp(64))), CompressedData="True")
    files["mha_missing_raw.mhd"] = meta_with(ElementDataFile="does_not_exist.raw")
    files["mha_raw_truncated.mhd"] = meta_with(ElementDataFile="mha_raw_truncated.raw")
    files["mha_raw_truncated.raw"] = floats(10)
    files["mha_data_file_pattern.mhd"] = meta_with(ElementDataFile="slice%03d.raw 1 4 1")
    files["mha_random_bytes.mha"] = bytes(rng.randrange(256) for _ in range(2048))
    files["mha_text_without_header.mha"] = b"hello world\nthis is not a MetaImage header\n"

    for name, data in sorted(files.items()):
        with open(os.path.join(out, name), "wb") as f:
            f.write(data)
    print("wrote %d files to %s" % (len(files), out))


if __name__ == "__main__":
    main()
