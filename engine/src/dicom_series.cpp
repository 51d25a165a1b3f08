// Listing the series of a DICOM folder or DICOMDIR from their headers, and choosing the one to mesh.

#include "engine/dicom_series.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>
#include <map>
#include <system_error>

#include "engine/error.h"

namespace engine {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxFolderDepth = 8;
// Slices whose cosines differ by less than this are of one orientation.
constexpr double kOrientationTolerance = 1e-4;
// A normal within about 37 degrees of a world axis names the slices after that axis (a tilted gantry's
// axial slices stay axial); farther from every axis they are oblique.
constexpr double kNamedOrientationCosine = 0.8;

std::string upper(std::string s) {
  for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> filesUnder(const std::string& folder) {
  std::vector<std::string> files;
  std::error_code ec;
  fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec), end;
  if (ec) throw IoError(folder, "cannot list the folder: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw IoError(folder, "cannot list the folder: " + ec.message());
    if (it.depth() >= kMaxFolderDepth) it.disable_recursion_pending();
    std::error_code fileEc;
    if (it->is_regular_file(fileEc)) files.push_back(it->path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::string> filesOf(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const fs::path dicomdir = fs::path(path) / "DICOMDIR";
    if (isDicomDir(dicomdir.string())) return readDicomDir(dicomdir.string());
    return filesUnder(path);
  }
  if (!fs::exists(path, ec)) throw IoError(path, "no such file or folder");
  if (isDicomDir(path)) return readDicomDir(path);
  return {path};
}

std::string orientationName(const Vec3& n) {
  const Vec3 a = glm::abs(n);
  const double top = std::max({a.x, a.y, a.z});
  if (top < kNamedOrientationCosine) return "oblique";
  return a.z == top ? "axial" : a.y == top ? "coronal" : "sagittal";
}

bool sameOrientation(const DicomHeader& a, const DicomHeader& b) {
  return glm::length(a.rowCosine - b.rowCosine) < kOrientationTolerance &&
         glm::length(a.columnCosine - b.columnCosine) < kOrientationTolerance;
}

// Fills what the series' slices say about it, sorting them along the normal.
void summarise(DicomSeries& s) {
  const DicomHeader& first = s.slices.front();
  s.number = first.seriesNumber;
  s.modality = first.modality;
  s.description = first.description;
  s.kernel = first.kernel;
  s.imageType = first.imageType;
  s.transferSyntax = first.transferSyntax;
  s.columns = first.columns;
  s.rows = first.rows;
  bool geometry = true;
  for (const DicomHeader& h : s.slices) {
    s.mixedSizes |= h.columns != first.columns || h.rows != first.rows;
    geometry &= h.hasGeometry;
    if (geometry) s.mixedOrientations |= !sameOrientation(h, first);
  }
  if (!geometry) {
    s.orientation = "none";
    return;
  }
  s.spacingX = first.spacingX;
  s.spacingY = first.spacingY;
  if (s.mixedOrientations) {
    s.orientation = "mixed";
    return;
  }
  const Vec3 n = first.normal();
  s.orientation = orientationName(n);
  std::stable_sort(s.slices.begin(), s.slices.end(), [&](const DicomHeader& a, const DicomHeader& b) {
    return glm::dot(a.position, n) < glm::dot(b.position, n);
  });
  if (s.slices.size() < 2) return;
  std::vector<double> gaps;
  for (size_t k = 1; k < s.slices.size(); ++k)
    gaps.push_back(glm::dot(s.slices[k].position - s.slices[k - 1].position, n));
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  s.sliceSpacing = gaps[gaps.size() / 2];
  const Vec3 step = s.slices.back().position - s.slices.front().position;
  const double along = glm::dot(step, n);
  if (along > 0.0) s.tiltDeg = std::acos(std::min(1.0, along / glm::length(step))) * 180.0 / M_PI;
}

// Marks localizers: ImageType LOCALIZER, slices of several orientations (a tri-planar scout), or a single
// slice whose orientation is not that of the largest series.
void markLocalizers(std::vector<DicomSeries>& all) {
  const DicomSeries* largest = nullptr;
  for (const DicomSeries& s : all) {
    if (!s.mixedOrientations && s.orientation != "none" && (!largest || s.slices.size() > largest->slices.size()))
      largest = &s;
  }
  for (DicomSeries& s : all) {
    for (const DicomHeader& h : s.slices) {
      if (h.isLocalizer()) s.localizer = "ImageType " + h.imageType;
    }
    if (s.localizer.empty() && s.mixedOrientations) s.localizer = "slices of several orientations";
    if (s.localizer.empty() && s.slices.size() == 1 && largest && largest->slices.size() > 1 &&
        s.orientation != "none" && !sameOrientation(s.slices[0], largest->slices[0]))
      s.localizer = "a single " + s.orientation + " slice beside " + largest->orientation + " series";
  }
}

bool isNumber(const std::string& s) {
  return !s.empty() && s.size() < 10 &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
}

std::string listOf(const std::vector<DicomSeries>& all) {
  std::string out;
  for (const DicomSeries& s : all) out += (out.empty() ? "" : "; ") + s.label();
  return out;
}

std::string mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g mm", v);
  return b;
}

// The kernel's bone score, or the description's when the kernel says neither.
int kernelScore(const DicomSeries& s) {
  const int k = boneKernelScore(s.kernel);
  return k != 0 ? k : boneKernelScore(s.description);
}

// How a against b ranks for bone, criterion by criterion; the first that differs decides. Returns the
// criterion's words for the loser ("" when they tie on everything the ranking looks at).
struct Ranking {
  int decided = 0;  // < 0: a first, > 0: b first
  std::string why;  // why the loser lost
};

Ranking rank(const DicomSeries& a, const DicomSeries& b) {
  auto decide = [](bool aWins, std::string why) { return Ranking{aWins ? -1 : 1, std::move(why)}; };
  const bool aCt = a.modality == "CT", bCt = b.modality == "CT";
  if (aCt != bCt) return decide(aCt, "not CT (" + (aCt ? b : a).modality + ")");
  const bool aAxial = a.orientation == "axial", bAxial = b.orientation == "axial";
  if (aAxial != bAxial) return decide(aAxial, "not axial (" + (aAxial ? b : a).orientation + ")");
  if (a.slices.size() != b.slices.size()) {
    const bool aMore = a.slices.size() > b.slices.size();
    return decide(aMore, "fewer slices (" + std::to_string((aMore ? b : a).slices.size()) + ")");
  }
  if (std::abs(a.sliceSpacing - b.sliceSpacing) > 1e-3 * std::max(a.sliceSpacing, b.sliceSpacing)) {
    const bool aThin = a.sliceSpacing < b.sliceSpacing;
    return decide(aThin, "thicker slices (" + mm((aThin ? b : a).sliceSpacing) + ")");
  }
  const int aBone = kernelScore(a), bBone = kernelScore(b);
  if (aBone != bBone) {
    const DicomSeries& loser = aBone > bBone ? b : a;
    return decide(aBone > bBone, std::string("same slices, ") +
                                     (kernelScore(loser) < 0 ? "a soft-tissue kernel" : "not a bone kernel") +
                                     (loser.kernel.empty() ? "" : " (" + loser.kernel + ")"));
  }
  if (a.number != b.number) return decide(a.number < b.number, "same slices and kernel, a higher number");
  return {};
}

// Why the automatic choice never takes s ("" when it may).
std::string exclusion(const DicomSeries& s) {
  if (s.isLocalizer()) return "a localizer: " + s.localizer;
  if (s.orientation == "none") return "no position or orientation";
  if (s.mixedSizes) return "slices of several sizes";
  return "";
}

}  // namespace

std::string DicomSeries::label() const {
  std::string s = "series " + (number >= 0 ? std::to_string(number) : std::string("?")) + " (" +
                  (modality.empty() ? std::string("no modality") : modality);
  if (!description.empty()) s += ", '" + description + "'";
  if (!kernel.empty()) s += ", kernel " + kernel;
  return s + ")";
}

int boneKernelScore(const std::string& text) {
  const std::string u = upper(text);
  for (const char* w : {"BONE", "SHARP", "EDGE", "DETAIL", "LUNG", "HIGH RES", "HIGHRES"})
    if (u.find(w) != std::string::npos) return 1;
  for (const char* w : {"SOFT", "STANDARD", "STND", "BRAIN", "SMOOTH"})
    if (u.find(w) != std::string::npos) return -1;
  // Siemens-style kernel names: H or B (head, body), an optional r/f/v, two digits: sharper as they grow.
  for (size_t i = 0; i + 2 < u.size(); ++i) {
    if ((u[i] != 'H' && u[i] != 'B') || (i > 0 && std::isalpha(static_cast<unsigned char>(u[i - 1])))) continue;
    size_t d = i + 1;
    if (d < u.size() && (u[d] == 'R' || u[d] == 'F' || u[d] == 'V')) ++d;
    if (d + 1 >= u.size() || !std::isdigit(static_cast<unsigned char>(u[d])) ||
        !std::isdigit(static_cast<unsigned char>(u[d + 1])))
      continue;
    const int sharpness = (u[d] - '0') * 10 + (u[d + 1] - '0');
    if (sharpness >= 60) return 1;
    if (sharpness >= 10 && sharpness < 50) return -1;
  }
  return 0;
}

std::vector<DicomSeries> scanDicomSeries(const std::string& path) {
  std::map<std::string, size_t> byUid;
  std::vector<DicomSeries> all;
  for (const std::string& file : filesOf(path)) {
    std::optional<DicomHeader> h = readDicomHeader(file);
    if (!h) continue;
    auto [it, added] = byUid.emplace(h->seriesUid, all.size());
    if (added) {
      all.emplace_back();
      all.back().uid = h->seriesUid;
    }
    all[it->second].slices.push_back(std::move(*h));
  }
  std::error_code ec;
  if (all.empty())
    throw IoError(path, fs::is_directory(path, ec) ? "no DICOM image slices in the folder" : "not a DICOM image");
  for (DicomSeries& s : all) summarise(s);
  markLocalizers(all);
  std::stable_sort(all.begin(), all.end(), [](const DicomSeries& a, const DicomSeries& b) {
    return a.number != b.number ? a.number < b.number : a.uid < b.uid;
  });
  return all;
}

DicomSeriesChoice chooseDicomSeries(const std::vector<DicomSeries>& all, const std::string& selector,
                                    const std::string& name) {
  if (all.empty()) throw IoError(name, "no DICOM series");
  if (!selector.empty()) {
    std::vector<size_t> hits;
    for (size_t i = 0; i < all.size(); ++i) {
      if (all[i].uid == selector || (isNumber(selector) && all[i].number == std::stoi(selector))) hits.push_back(i);
    }
    if (hits.empty()) throw IoError(name, "no series " + selector + " (there are: " + listOf(all) + ")");
    if (hits.size() > 1) {
      std::string uids;
      for (size_t i : hits) uids += (uids.empty() ? "" : ", ") + all[i].uid;
      throw IoError(name, "series number " + selector + " names " + std::to_string(hits.size()) +
                              " series; give the UID of one: " + uids);
    }
    return {hits[0], all[hits[0]].label() + ": asked for"};
  }
  std::vector<size_t> candidates;
  std::string excluded;
  for (size_t i = 0; i < all.size(); ++i) {
    if (exclusion(all[i]).empty())
      candidates.push_back(i);
    else
      excluded += (excluded.empty() ? "" : "; ") + all[i].label() + " " + exclusion(all[i]);
  }
  if (candidates.empty())
    throw IoError(name, "no series to read automatically: " + excluded + " (give --series to read one anyway)");
  size_t best = candidates[0];
  for (size_t i : candidates) {
    if (rank(all[i], all[best]).decided < 0) best = i;
  }
  const DicomSeries& b = all[best];
  std::string reason = b.label() + ": " + (b.modality == "CT" ? "" : "no CT series; ") + b.orientation + ", " +
                       std::to_string(b.slices.size()) + " slices" +
                       (b.slices.size() > 1 ? " every " + mm(b.sliceSpacing) : std::string());
  if (kernelScore(b) > 0) reason += ", a bone kernel";
  std::string over;
  for (size_t i = 0; i < all.size(); ++i) {
    if (i == best) continue;
    const std::string why = exclusion(all[i]).empty() ? rank(b, all[i]).why : exclusion(all[i]);
    over += (over.empty() ? "" : "; ") + all[i].label() + " " + (why.empty() ? "ties" : why);
  }
  if (!over.empty()) reason += "; over " + over;
  return {best, reason};
}

}  // namespace engine
