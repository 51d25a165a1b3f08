// One DICOM series to a Volume: choose it, plan its slices from the headers, decode, stack.

#include "engine/dicom_volume.h"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <system_error>

#include "engine/dicom_file.h"
#include "engine/error.h"
#include "engine/slice_stack.h"
#include "engine/volume_io.h"

namespace engine {
namespace {

namespace fs = std::filesystem;

// The series' slices as one geometry; refuses what cannot be stacked.
SliceGeometry geometryOf(const std::string& name, const DicomSeries& s) {
  const DicomHeader& first = s.slices.front();
  SliceGeometry g;
  g.columns = first.columns;
  g.rows = first.rows;
  g.rowCosine = first.rowCosine;
  g.columnCosine = first.columnCosine;
  g.spacingX = first.spacingX;
  g.spacingY = first.spacingY;
  g.thickness = first.thickness;
  for (const DicomHeader& h : s.slices) {
    const std::string where = "slice " + fs::path(h.file).filename().string() + ": ";
    if (h.frames > 1)
      throw IoError(name, where + "multi-frame images are not read (give a series of single-frame slices)");
    if (h.samplesPerPixel != 1) throw IoError(name, where + "not a greyscale image");
    if (!h.hasGeometry) throw IoError(name, where + "no ImagePositionPatient, ImageOrientationPatient or PixelSpacing");
    if (h.columns != first.columns || h.rows != first.rows) {
      throw IoError(name, "mixed slice sizes: " + fs::path(first.file).filename().string() + " is " +
                              std::to_string(first.columns) + "x" + std::to_string(first.rows) + ", " +
                              fs::path(h.file).filename().string() + " is " + std::to_string(h.columns) + "x" +
                              std::to_string(h.rows));
    }
    if (glm::length(h.rowCosine - first.rowCosine) > 1e-4 || glm::length(h.columnCosine - first.columnCosine) > 1e-4)
      throw IoError(name, "mixed slice orientations (" + fs::path(first.file).filename().string() + " and " +
                              fs::path(h.file).filename().string() + ")");
    if (std::abs(h.spacingX - first.spacingX) > 1e-6 * first.spacingX ||
        std::abs(h.spacingY - first.spacingY) > 1e-6 * first.spacingY)
      throw IoError(name, "mixed pixel spacings (" + fs::path(first.file).filename().string() + " and " +
                              fs::path(h.file).filename().string() + ")");
    g.positions.push_back(h.position);
    g.names.push_back(fs::path(h.file).filename().string());
  }
  return g;
}

}  // namespace

DicomVolume readDicomVolume(const std::string& path, const std::string& selector) {
  std::vector<DicomSeries> all = scanDicomSeries(path);
  const DicomSeriesChoice choice = chooseDicomSeries(all, selector, path);
  DicomVolume out;
  out.series = std::move(all[choice.index]);
  out.reason = choice.reason;
  const SliceGeometry geometry = geometryOf(path, out.series);
  const SlicePlan plan = planSlices(path, geometry);
  std::vector<std::vector<float>> pixels;
  pixels.reserve(out.series.slices.size());
  for (const DicomHeader& h : out.series.slices) {
    pixels.push_back(readDicomPixels(h.file));
    if (pixels.back().size() != size_t(h.columns) * h.rows)
      throw IoError(path,
                    "slice " + fs::path(h.file).filename().string() + ": pixel count differs from Rows x Columns");
  }
  out.volume = stackSlices(path, geometry, plan, pixels);
  out.warnings = plan.warnings;
  if (plan.sheared) {
    char line[200];
    std::snprintf(
        line, sizeof line,
        "the slices are sheared by a %.3g degree gantry tilt: resampled onto a %dx%dx%d grid in patient space",
        plan.tiltDeg, out.volume.nx, out.volume.ny, out.volume.nz);
    out.warnings.push_back(line);
  }
  return out;
}

bool isDicomPath(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return true;
  if (!fs::is_regular_file(path, ec)) return false;
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".dcm" || ext == ".dicom" || fs::path(path).filename() == "DICOMDIR") return true;
  std::ifstream in(path, std::ios::binary);
  char head[132] = {};
  in.read(head, sizeof head);
  return in.gcount() == 132 && std::string(head + 128, 4) == "DICM";
}

namespace detail {

Volume readDicomSeries(const std::string& folder) { return readDicomVolume(folder).volume; }

}  // namespace detail
}  // namespace engine
