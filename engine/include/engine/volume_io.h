#pragma once
// Reading and writing CT volumes: INR (CGAL/Inrimage, optionally gzip-compressed), NRRD (attached or
// detached, raw/gzip/ascii), MetaImage (.mha attached, .mhd + raw, optionally zlib-compressed) and a folder
// of DICOM CT slices (through GDCM). Lengths are millimetres; values become float in file units, and DICOM
// values become Hounsfield units (RescaleSlope/RescaleIntercept applied).
//
// Every reader refuses a malformed file with IoError ("path: problem", one line): truncated data, sizes
// that are zero, negative, overflow or exceed what the file can hold, unknown types, non-finite or
// non-positive spacing, missing keys, corrupt or bomb-like compressed data. A reader never allocates more
// than the bytes the file actually holds (compressed data are inflated incrementally and capped by the
// declared size) and never more than kMaxVolumeVoxels voxels.
//
// Sections: reading / writing / helpers shared by the readers.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "engine/volume.h"

namespace engine {

// The largest volume a reader accepts: 2^31 voxels (8 GiB of float), far above any CT (512^3 is 2^27).
inline constexpr size_t kMaxVolumeVoxels = size_t(1) << 31;

// === Reading

// Reads path by its extension: .inr, .inr.gz, .nrrd, .nhdr (+ its detached data file), .mha, .mhd
// (+ its raw file), or DICOM: a folder, a DICOMDIR or a .dcm file (the series dicom_volume.h picks; non-image
// files are ignored).
// Extensions are matched case-insensitively; a .inr file is inflated when it starts with the gzip magic.
// Throws IoError naming path (or the offending slice) and the problem.
Volume readVolume(const std::string& path);

// Reads a volume held in memory, for fuzzing and embedded data. formatExtension: "inr", "inr.gz", "nrrd"
// or "mha" (a leading dot and case are ignored). Detached data files are refused: nothing is read from
// disk. name is the label used in error messages.
Volume readVolumeFromMemory(std::string_view bytes, const std::string& formatExtension,
                            const std::string& name = "<memory>");

// True for the extensions readVolume accepts (.dcm and DICOMDIR included), or an existing folder (a DICOM
// series candidate).
bool isVolumePath(const std::string& path);

// === Writing (float32 little-endian samples; the file is written to path.tmp and renamed, so a failure
// leaves no half-written file). Precondition: v.values.size() == v.nVoxels() > 0.

// Writes by extension: .inr (256-byte-multiple header, origin as TX/TY/TZ), .inr.gz, .nrrd (raw),
// .mha (MetaImage, data attached). Throws IoError for another extension or a write failure.
void writeVolume(const Volume& v, const std::string& path);

// Writes an attached-data NRRD, raw or gzip-encoded.
void writeNrrd(const Volume& v, const std::string& path, bool gzip);

// Writes a DICOM CT series into folder (created if needed): one file per slice k, int16 stored values
// s = round((value - rescaleIntercept) / rescaleSlope), so value = s * slope + intercept within slope/2.
// ImagePositionPatient = v.position(0, 0, k), ImageOrientationPatient = identity, PixelSpacing and
// SliceThickness from v.spacing. InstanceNumber and file names are shuffled relative to position (a
// reader must sort by position). Throws IoError when a value does not fit int16 with the given slope and
// intercept (choose them to cover the range), when slope <= 0, or when a file cannot be written.
// dicom_write.h has the form with every option (transfer syntax, series fields, slice placement).
void writeDicomSeries(const Volume& v, const std::string& folder, double rescaleSlope = 1.0,
                      double rescaleIntercept = -1024.0);

// === Helpers shared by the readers (not for callers)
namespace detail {

// Reads the DICOM series readDicomVolume picks in a folder, DICOMDIR or file (dicom_volume.cpp; keeps GDCM
// out of this translation unit).
Volume readDicomSeries(const std::string& folder);

// Turns a grid whose axis a runs along the world vector axes[a] (length = spacing in mm) into an
// axis-aligned Volume. When each axis runs along +-one world axis (a signed permutation, tolerance 1e-6
// of the length), the samples are reordered so that the Volume's x, y, z are world x, y, z, preserving
// every voxel's world position. Otherwise (oblique axes) the lengths become the spacing, the index order is
// kept and the rotation is dropped: the volume is then in its own index frame (a CT of a tilted gantry).
// dims are the sizes along the grid axes; values is x-fastest in grid order and is consumed.
// Throws IoError(name, ...) for a zero-length or non-finite axis.
Volume orientToWorldAxes(const std::string& name, std::array<int, 3> dims, const std::array<Vec3, 3>& axes,
                         const Vec3& origin, std::vector<float>&& values);

}  // namespace detail
}  // namespace engine
