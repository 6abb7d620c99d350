// DICOM series with GDCM (Grassroots DICOM, Debian's libgdcm-dev). A folder (or one slice file,
// which names its folder and series) is scanned header by header (gdcm::Scanner: no pixel data
// read); the files are grouped by Series Instance UID and the largest series (or
// ReadOptions::series) is read. Slices are ordered by Image Position (Patient) projected on the
// slice normal (the cross product of Image Orientation (Patient)'s row and column directions),
// not by file name; the slice spacing comes from those positions, the in-plane spacing from
// Pixel Spacing. A series whose slices are not one regular stack — orientations or sizes that
// differ, positions that repeat, gaps that are uneven (missing slices), positions that drift
// in the slice plane (gantry tilt) — is refused with the reason, never read distorted. Rescale
// Slope/Intercept are applied per slice and MONOCHROME1 inverted; the samples are stored as the
// values need (uint8, int16, uint16, else float32). GDCM decodes the compressed transfer
// syntaxes it was built with (JPEG, JPEG-LS, JPEG 2000, RLE); a slice it cannot decode is
// refused naming its transfer syntax.
#include <gdcmDirectory.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmScanner.h>
#include <gdcmTrace.h>
#include <gdcmUIDs.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "io_common.h"

namespace pcube {
namespace {

using detail::Fail;
namespace fs = std::filesystem;

const gdcm::Tag kSeriesUid(0x0020, 0x000e), kPosition(0x0020, 0x0032), kOrientation(0x0020, 0x0037), kRows(0x0028, 0x0010),
    kColumns(0x0028, 0x0011), kPixelSpacing(0x0028, 0x0030), kModality(0x0008, 0x0060), kDescription(0x0008, 0x103e),
    kBitsAllocated(0x0028, 0x0100), kSamplesPerPixel(0x0028, 0x0002), kFrames(0x0028, 0x0008), kTransferSyntax(0x0002, 0x0010);

std::string Value(const gdcm::Scanner& s, const std::string& file, const gdcm::Tag& t) {
  const char* v = s.GetValue(file.c_str(), t);
  return v != nullptr ? detail::Trim(v) : std::string();
}

// "a\b\c" (DICOM's multi-value separator) as `count` finite reals.
bool Reals(const std::string& text, std::size_t count, std::vector<double>* out) {
  std::string spaced = text;
  std::replace(spaced.begin(), spaced.end(), '\\', ' ');
  return detail::ParseReals(spaced, count, out);
}

std::string Number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

using Vec = std::array<double, 3>;
double Dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec Cross(const Vec& a, const Vec& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
std::string VecText(const Vec& v) { return "(" + Number(v[0]) + ", " + Number(v[1]) + ", " + Number(v[2]) + ")"; }

struct Slice {
  std::string file;
  Vec position;
  double depth = 0;  // position along the slice normal
};

}  // namespace

Result<Volume> ReadDicom(const std::string& path, const ReadOptions& options) {
  Result<Volume> whole = detail::Guarded(path, [&]() -> Result<Volume> {
    gdcm::Trace::SetError(false);  // GDCM's own messages; ours name the file and the problem
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetDebug(false);
    std::error_code ec;
    const bool is_folder = fs::is_directory(path, ec);
    if (!is_folder) detail::FileSize(path);  // exists, a regular file
    const std::string folder = is_folder ? path : fs::path(path).parent_path().string();
    gdcm::Directory directory;
    directory.Load(folder.empty() ? "." : folder, false);
    gdcm::Directory::FilenamesType files = directory.GetFilenames();
    if (files.size() > 100000) Fail(path, "more than 100000 files in the folder");
    gdcm::Scanner scanner;
    for (const gdcm::Tag& t : {kSeriesUid, kPosition, kOrientation, kRows, kColumns, kPixelSpacing, kModality, kDescription,
                               kBitsAllocated, kSamplesPerPixel, kFrames, kTransferSyntax})
      scanner.AddTag(t);
    if (!scanner.Scan(files)) Fail(path, "the folder could not be scanned for DICOM files");
    std::map<std::string, std::vector<std::string>> series;  // UID → files
    for (const std::string& f : files)
      if (scanner.IsKey(f.c_str()) && !Value(scanner, f, kSeriesUid).empty()) series[Value(scanner, f, kSeriesUid)].push_back(f);
    std::string chosen = options.series;
    if (!is_folder) {
      const std::string own = scanner.IsKey(files.empty() ? "" : path.c_str()) ? Value(scanner, path, kSeriesUid) : "";
      std::string match;
      for (const auto& [uid, list] : series)
        for (const std::string& f : list)
          if (fs::equivalent(f, path, ec)) match = uid;
      if (match.empty() && own.empty()) Fail(path, "not a DICOM image file (no Series Instance UID)");
      if (chosen.empty()) chosen = match.empty() ? own : match;
    }
    if (series.empty()) Fail(path, "no DICOM image files with a Series Instance UID in " + (folder.empty() ? "." : folder));
    if (chosen.empty()) {
      std::size_t most = 0;
      for (const auto& [uid, list] : series)
        if (list.size() > most) most = list.size(), chosen = uid;
    } else if (series.count(chosen) == 0) {
      std::string known;
      for (const auto& [uid, list] : series) known += (known.empty() ? "" : ", ") + uid;
      Fail(path, "--series " + chosen + ": no such series here (the folder holds " + known + ")");
    }
    const std::vector<std::string>& names = series[chosen];
    const std::string& first = names.front();
    if (!Value(scanner, first, kFrames).empty() && Value(scanner, first, kFrames) != "1") {
      Fail(first,
           "a multi-frame image (Number of Frames " + Value(scanner, first, kFrames) + "): pcube reads series of single slices");
    }
    if (!Value(scanner, first, kSamplesPerPixel).empty() && Value(scanner, first, kSamplesPerPixel) != "1") {
      Fail(first, "Samples per Pixel " + Value(scanner, first, kSamplesPerPixel) + " (colour): pcube reads grey-level slices");
    }
    if (names.size() == 1) {
      Fail(path, "series " + chosen + " is one 2-D image (" + fs::path(first).filename().string() +
                     "): pcube renders volumes; give the folder of a series of slices");
    }
    std::int64_t rows = 0, columns = 0, bits = 0;
    if (!detail::ParseInteger(Value(scanner, first, kRows), 1, 65535, &rows) ||
        !detail::ParseInteger(Value(scanner, first, kColumns), 1, 65535, &columns)) {
      Fail(first, "not an image (no valid Rows and Columns)");
    }
    if (!detail::ParseInteger(Value(scanner, first, kBitsAllocated), 1, 64, &bits)) Fail(first, "missing or bad Bits Allocated");
    std::vector<double> iop;
    if (!Reals(Value(scanner, first, kOrientation), 6, &iop)) {
      Fail(first, "no Image Orientation (Patient): the slices' order and spacing are unknown");
    }
    const Vec row{iop[0], iop[1], iop[2]}, column{iop[3], iop[4], iop[5]};
    Vec normal = Cross(row, column);
    const double length = std::sqrt(Dot(normal, normal));
    if (!(length > 0.5)) Fail(first, "Image Orientation (Patient) is not two unit directions");
    for (double& x : normal) x /= length;
    std::vector<Slice> slices;
    for (const std::string& f : names) {
      if (Value(scanner, f, kRows) != Value(scanner, first, kRows) || Value(scanner, f, kColumns) != Value(scanner, first, kColumns)) {
        Fail(path, "mixed slice sizes in series " + chosen + ": " + fs::path(first).filename().string() + " is " +
                       std::to_string(columns) + "×" + std::to_string(rows) + ", " + fs::path(f).filename().string() + " " +
                       Value(scanner, f, kColumns) + "×" + Value(scanner, f, kRows));
      }
      std::vector<double> o, p;
      if (!Reals(Value(scanner, f, kOrientation), 6, &o)) Fail(f, "no Image Orientation (Patient)");
      for (int i = 0; i < 6; ++i)
        if (std::fabs(o[i] - iop[i]) > 1e-4) Fail(path, "slice orientations differ within series " + chosen + " (" + f + ")");
      if (!Reals(Value(scanner, f, kPosition), 3, &p)) Fail(f, "no Image Position (Patient): the slice's place is unknown");
      const Vec position{p[0], p[1], p[2]};
      slices.push_back({f, position, Dot(position, normal)});
    }
    std::sort(slices.begin(), slices.end(), [](const Slice& a, const Slice& b) { return a.depth < b.depth; });
    const double extent = slices.back().depth - slices.front().depth;
    const double step = extent / static_cast<double>(slices.size() - 1);
    auto name = [&](std::size_t i) { return fs::path(slices[i].file).filename().string(); };
    for (std::size_t i = 0; i + 1 < slices.size(); ++i) {  // repeats first: they make the gaps uneven too
      if (!(slices[i + 1].depth - slices[i].depth > 1e-6 * std::max(1.0, std::fabs(step)))) {
        Fail(path, "two slices at the same position " + VecText(slices[i].position) + " (" + name(i) + ", " + name(i + 1) +
                       "): duplicate slices?");
      }
    }
    for (std::size_t i = 0; i + 1 < slices.size(); ++i) {
      const double gap = slices[i + 1].depth - slices[i].depth;
      const std::string a = name(i), b = name(i + 1);
      if (std::fabs(gap - step) > 0.01 * step) {
        Fail(path, "uneven slice positions: " + Number(gap) + " mm between " + a + " and " + b + " against " + Number(step) +
                       " mm on average (missing slices?)");
      }
      Vec d;
      for (int k = 0; k < 3; ++k) d[k] = slices[i + 1].position[k] - slices[i].position[k] - gap * normal[k];
      if (std::sqrt(Dot(d, d)) > 0.01 * gap) {
        Fail(path, "the slices shift by " + Number(std::sqrt(Dot(d, d))) + " mm in their own plane from " + a + " to " + b +
                       " (gantry tilt or a sheared series): pcube reads regular stacks only");
      }
    }
    std::vector<double> pixel_spacing;
    std::array<double, 3> spacing{1, 1, step};
    Volume::Facts facts;
    if (Reals(Value(scanner, first, kPixelSpacing), 2, &pixel_spacing) && pixel_spacing[0] > 0 && pixel_spacing[1] > 0) {
      spacing[0] = pixel_spacing[1];  // Pixel Spacing is (between rows, between columns)
      spacing[1] = pixel_spacing[0];
    } else {
      facts.emplace_back("spacing", "no Pixel Spacing: 1 mm used in the slice plane (give --spacing to set it)");
    }
    const std::array<std::int64_t, 3> dims{columns, rows, static_cast<std::int64_t>(slices.size())};
    detail::CheckedBytes(path, dims, SampleType::kFloat32, options.max_voxels);
    // A slice's samples held to its file before GDCM allocates them: at most 1100 bytes of
    // samples per byte of file. A guard against headers that lie, loose enough for RLE (64:1 at
    // most, by its format) and usual JPEG slices; not a limit every codec keeps (a uniform slice
    // in JPEG-LS can pack tighter, and is then refused).
    const std::uint64_t slice_bytes = static_cast<std::uint64_t>(rows) * columns * static_cast<std::uint64_t>((bits + 7) / 8);
    const std::uint64_t count = static_cast<std::uint64_t>(rows) * columns;
    std::vector<float> values(count * slices.size());
    bool integers = true;
    double lo = 1e300, hi = -1e300;
    std::string stored_text;
    bool monochrome1 = false;
    std::vector<char> buffer;
    for (std::size_t z = 0; z < slices.size(); ++z) {
      const std::string& f = slices[z].file;
      if (slice_bytes / 1100 > detail::FileSize(f)) Fail(f, "declares more samples than the file can hold");
      gdcm::ImageReader reader;
      reader.SetFileName(f.c_str());
      if (!reader.Read()) Fail(f, "not a readable DICOM image");
      const gdcm::Image& image = reader.GetImage();
      const gdcm::PixelFormat& pf = image.GetPixelFormat();
      const unsigned* d = image.GetDimensions();
      if (image.GetNumberOfDimensions() != 2 || d[0] != static_cast<unsigned>(columns) || d[1] != static_cast<unsigned>(rows) ||
          pf.GetSamplesPerPixel() != 1) {
        Fail(f, "not a single grey-level slice of " + std::to_string(columns) + "×" + std::to_string(rows));
      }
      if (image.GetBufferLength() != slice_bytes) Fail(f, "pixel data size does not match Rows, Columns and Bits Allocated");
      buffer.resize(slice_bytes);
      if (!image.GetBuffer(buffer.data())) {
        const std::string uid = detail::Trim(image.GetTransferSyntax().GetString());
        gdcm::UIDs known;
        const std::string syntax = known.SetFromUID(uid.c_str()) && known.GetName() != nullptr ? known.GetName() : "unknown";
        Fail(f, "GDCM cannot decode its pixel data (transfer syntax " + uid + ", " + syntax + ")");
      }
      const double slope = image.GetSlope(), intercept = image.GetIntercept();
      if (!std::isfinite(slope) || !std::isfinite(intercept) || slope == 0) Fail(f, "bad Rescale Slope/Intercept");
      monochrome1 = image.GetPhotometricInterpretation() == gdcm::PhotometricInterpretation::MONOCHROME1;
      const bool sign = pf.GetPixelRepresentation() == 1;
      const std::size_t bytes = (bits + 7) / 8;
      for (std::uint64_t i = 0; i < count; ++i) {
        const char* p = buffer.data() + i * bytes;
        double stored = 0;
        if (bytes == 1) {
          stored = sign ? static_cast<double>(static_cast<std::int8_t>(*p)) : static_cast<double>(static_cast<std::uint8_t>(*p));
        } else if (bytes == 2) {
          std::uint16_t u;
          std::memcpy(&u, p, 2);
          stored = sign ? static_cast<double>(static_cast<std::int16_t>(u)) : static_cast<double>(u);
        } else if (bytes == 4) {
          std::uint32_t u;
          std::memcpy(&u, p, 4);
          stored = sign ? static_cast<double>(static_cast<std::int32_t>(u)) : static_cast<double>(u);
        } else {
          Fail(f, "Bits Allocated " + std::to_string(bits) + " (pcube reads 8, 16 and 32)");
        }
        const double v = stored * slope + intercept;
        values[z * count + i] = static_cast<float>(v);
        integers = integers && v == std::floor(v) && std::fabs(v) < 16777216;
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
      if (z == 0) {
        stored_text = std::to_string(bits) + "-bit " + (sign ? "signed" : "unsigned") + ", " +
                      image.GetPhotometricInterpretation().GetString();
        if (slope != 1 || intercept != 0) stored_text += ", rescale slope " + Number(slope) + " intercept " + Number(intercept);
      }
    }
    if (monochrome1) {  // low values are white: inverted within the data's range, so that bright is high
      for (float& v : values) v = static_cast<float>(lo + hi - v);
    }
    const SampleType type = !integers                           ? SampleType::kFloat32
                            : lo >= 0 && hi <= 255 && bits == 8 ? SampleType::kUInt8
                            : lo >= -32768 && hi <= 32767       ? SampleType::kInt16
                            : lo >= 0 && hi <= 65535            ? SampleType::kUInt16
                                                                : SampleType::kFloat32;
    Volume v(dims, type, spacing);
    auto fill = [&](auto zero) {
      auto* out = reinterpret_cast<decltype(zero)*>(v.bytes());
      for (std::size_t i = 0; i < values.size(); ++i) out[i] = static_cast<decltype(zero)>(values[i]);
    };
    switch (type) {
      case SampleType::kUInt8: fill(std::uint8_t{}); break;
      case SampleType::kInt16: fill(std::int16_t{}); break;
      case SampleType::kUInt16: fill(std::uint16_t{}); break;
      case SampleType::kFloat32: fill(float{}); break;
    }
    std::string others;
    for (const auto& [uid, list] : series)
      if (uid != chosen) others += (others.empty() ? "" : "; ") + uid + " (" + std::to_string(list.size()) + " files)";
    facts.insert(facts.begin(), {{"format", "DICOM series, " + std::to_string(slices.size()) + " slices"},
                                 {"series", chosen + (options.series.empty() && !others.empty() ? " (the largest here)" : "")},
                                 {"modality", Value(scanner, first, kModality)},
                                 {"description", Value(scanner, first, kDescription)}});
    facts.emplace_back("stored as", stored_text + (monochrome1 ? " (inverted)" : "") + " → " + std::string(SampleTypeName(type)));
    facts.emplace_back("orientation", "i along " + VecText(row) + ", j along " + VecText(column) + ", k along " + VecText(normal) +
                                          " (patient LPS); first slice at " + VecText(slices.front().position));
    if (!others.empty()) facts.emplace_back("other series", others + " (--series UID reads one)");
    v.set_name(path);
    std::vector<std::string> sources;
    for (const Slice& s : slices) sources.push_back(s.file);
    v.set_source_files(std::move(sources));
    v.set_facts(std::move(facts));
    return v;
  });
  return detail::CutRegion(path, options.region, std::move(whole));  // read whole, then cut
}

}  // namespace pcube
