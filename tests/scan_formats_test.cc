// The scan formats: DICOM series (written here by GDCM itself from known volumes, so every
// value, position and spacing is known) and NIfTI files (written here byte by byte: the
// malformed ones a reader must refuse). Values against nibabel's reading of Debian's NIfTI
// test files are checked by tools/python/tests/test_scan_formats.py.
#include <gdcmAttribute.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageWriter.h>
#include <gdcmMediaStorage.h>
#include <gtest/gtest.h>
#include <nifti1.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "pcube/io.h"
#include "test_util.h"

namespace pcube {
namespace {

namespace fs = std::filesystem;

// How a written series deviates from a regular one.
struct SeriesSpec {
  std::string uid = "1.2.826.0.1.3680043.2.1125.1";
  int nx = 12, ny = 10, nz = 9;
  double dx = 0.7, dy = 0.8, dz = 1.5;
  double slope = 1, intercept = -1024;
  bool monochrome1 = false;
  gdcm::TransferSyntax::TSType syntax = gdcm::TransferSyntax::ExplicitVRLittleEndian;
  int skip = -1;           // a slice left out (missing slice)
  int duplicate = -1;      // a slice written twice at the same position
  double tilt = 0;         // in-plane shift per slice (mm): gantry tilt
  int other_size = -1;     // a slice of another size
  std::uint32_t seed = 7;  // file names shuffled by this seed
};

// The stored value of voxel (i, j, k): a pattern that differs everywhere.
std::uint16_t Stored(int i, int j, int k) { return static_cast<std::uint16_t>(900 + 37 * i + 101 * j + 503 * k); }

void WriteSeries(const std::string& dir, const SeriesSpec& s) {
  fs::create_directories(dir);
  std::mt19937 rng(s.seed);
  for (int k = 0; k < s.nz; ++k) {
    if (k == s.skip) continue;
    for (int copy = 0; copy < (k == s.duplicate ? 2 : 1); ++copy) {
      const int nx = k == s.other_size ? s.nx + 1 : s.nx;
      gdcm::ImageWriter w;
      gdcm::Image& im = w.GetImage();
      im.SetNumberOfDimensions(2);
      im.SetDimension(0, static_cast<unsigned>(nx));
      im.SetDimension(1, static_cast<unsigned>(s.ny));
      im.SetPixelFormat(gdcm::PixelFormat::UINT16);
      im.SetPhotometricInterpretation(s.monochrome1 ? gdcm::PhotometricInterpretation::MONOCHROME1
                                                    : gdcm::PhotometricInterpretation::MONOCHROME2);
      im.SetSpacing(0, s.dx);
      im.SetSpacing(1, s.dy);
      im.SetSpacing(2, s.dz);
      // Slices stacked along -z of the patient (a head-first axial series), shifted by tilt.
      const double origin[3] = {-10 + s.tilt * k, 20, 5 - s.dz * k};
      for (unsigned a = 0; a < 3; ++a) im.SetOrigin(a, origin[a]);  // (the array form keeps only two for a 2-D image)
      const double cosines[6] = {1, 0, 0, 0, 1, 0};
      im.SetDirectionCosines(cosines);
      im.SetSlope(s.slope);
      im.SetIntercept(s.intercept);
      std::vector<std::uint16_t> pixels(static_cast<std::size_t>(nx) * s.ny);
      for (int j = 0; j < s.ny; ++j)
        for (int i = 0; i < nx; ++i) pixels[static_cast<std::size_t>(j) * nx + i] = Stored(i, j, k);
      gdcm::DataElement data(gdcm::Tag(0x7fe0, 0x0010));
      data.SetByteValue(reinterpret_cast<const char*>(pixels.data()), static_cast<std::uint32_t>(pixels.size() * 2));
      im.SetDataElement(data);
      gdcm::DataSet& ds = w.GetFile().GetDataSet();
      gdcm::Attribute<0x0008, 0x0016> sop_class;
      sop_class.SetValue(gdcm::MediaStorage::GetMSString(gdcm::MediaStorage::CTImageStorage));
      ds.Replace(sop_class.GetAsDataElement());
      gdcm::Attribute<0x0020, 0x000e> series;
      series.SetValue(s.uid);
      ds.Replace(series.GetAsDataElement());
      gdcm::Attribute<0x0008, 0x0060> modality;
      modality.SetValue("CT");
      ds.Replace(modality.GetAsDataElement());
      if (s.syntax != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
        gdcm::ImageChangeTransferSyntax change;
        change.SetTransferSyntax(s.syntax);
        change.SetInput(im);
        ASSERT_TRUE(change.Change()) << gdcm::TransferSyntax::GetTSString(s.syntax);
        w.SetImage(change.GetOutput());
      }
      const std::string name = dir + "/IM" + std::to_string(rng() % 1000000) + "_" + std::to_string(copy) + ".dcm";
      w.SetFileName(name.c_str());
      ASSERT_TRUE(w.Write()) << name;
    }
  }
}

class ScanFormats : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

// The written series read back: positions sorted along the normal, not by name; spacing from
// the positions; rescale applied.
void ExpectSeries(const Volume& v, const SeriesSpec& s, const std::function<double(double)>& value) {
  ASSERT_EQ(v.dims(), (std::array<std::int64_t, 3>{s.nx, s.ny, s.nz}));
  EXPECT_NEAR(v.spacing()[0], s.dx, 1e-9);
  EXPECT_NEAR(v.spacing()[1], s.dy, 1e-9);
  EXPECT_NEAR(v.spacing()[2], s.dz, 1e-6);
  // The normal is +z, and the slices go down: the lowest position (the last written) is k = 0.
  std::int64_t wrong = 0;
  for (int k = 0; k < s.nz; ++k)
    for (int j = 0; j < s.ny; ++j)
      for (int i = 0; i < s.nx; ++i) wrong += v.At(i, j, k) != value(Stored(i, j, s.nz - 1 - k));
  EXPECT_EQ(wrong, 0);
}

std::function<double(double)> Rescaled(const SeriesSpec& s) {
  return [s](double stored) { return stored * s.slope + s.intercept; };
}

TEST_F(ScanFormats, ADicomSeriesReadsBackExactlyWhateverItsFileNames) {
  SeriesSpec s;
  WriteSeries(dir_, s);
  SeriesSpec other = s;  // a second, smaller series in the same folder
  other.uid = "1.2.826.0.1.3680043.2.1125.2", other.nz = 3, other.seed = 9;
  WriteSeries(dir_, other);
  auto v = ReadVolumeFile(dir_);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->type(), SampleType::kInt16);  // CT in Hounsfield units
  ExpectSeries(v.value(), s, Rescaled(s));
  std::string facts;
  for (const auto& [k, t] : v->facts()) facts += k + ": " + t + "\n";
  EXPECT_NE(facts.find("series: " + s.uid + " (the largest here)"), std::string::npos) << facts;
  EXPECT_NE(facts.find("other series: " + other.uid + " (3 files)"), std::string::npos) << facts;
  EXPECT_NE(facts.find("modality: CT"), std::string::npos) << facts;
  EXPECT_NE(facts.find("9 slices"), std::string::npos) << facts;
  EXPECT_EQ(v->source_files().size(), 9u);
  // --series reads the other; one slice file names its own series.
  ReadOptions o;
  o.series = other.uid;
  auto w = ReadVolumeFile(dir_, o);
  ASSERT_TRUE(w.ok()) << w.status().message();
  ExpectSeries(w.value(), other, Rescaled(other));
  auto x = ReadVolumeFile(w->source_files().front());
  ASSERT_TRUE(x.ok()) << x.status().message();
  EXPECT_EQ(x->dims()[2], 3);
  o.series = "1.2.3";
  auto bad = ReadVolumeFile(dir_, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("--series 1.2.3: no such series"), std::string::npos) << bad.status().message();
}

TEST_F(ScanFormats, RescaleAndMonochrome1GiveTheValuesTheScannerMeant) {
  SeriesSpec s;
  s.slope = 0.25, s.intercept = -3.5;
  WriteSeries(dir_ + "/a", s);
  auto v = ReadVolumeFile(dir_ + "/a");
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->type(), SampleType::kFloat32);
  ExpectSeries(v.value(), s, Rescaled(s));
  SeriesSpec m;
  m.monochrome1 = true, m.intercept = 0;
  WriteSeries(dir_ + "/b", m);
  auto w = ReadVolumeFile(dir_ + "/b");
  ASSERT_TRUE(w.ok()) << w.status().message();
  // Inverted within the data's range: lo + hi - v; the darkest stored sample became the brightest.
  const double lo = Stored(0, 0, 0), hi = Stored(m.nx - 1, m.ny - 1, m.nz - 1);
  ExpectSeries(w.value(), m, [&](double stored) { return lo + hi - stored; });
  EXPECT_EQ(w->At(0, 0, m.nz - 1), hi);
}

TEST_F(ScanFormats, CompressedTransferSyntaxesDecodeToTheSameSamples) {
  for (auto syntax : {gdcm::TransferSyntax::RLELossless, gdcm::TransferSyntax::JPEGLosslessProcess14_1,
                      gdcm::TransferSyntax::JPEGLSLossless, gdcm::TransferSyntax::JPEG2000Lossless}) {
    SCOPED_TRACE(gdcm::TransferSyntax::GetTSString(syntax));
    SeriesSpec s;
    s.syntax = syntax;
    const std::string dir = dir_ + "/" + std::to_string(static_cast<int>(syntax));
    WriteSeries(dir, s);
    auto v = ReadVolumeFile(dir);
    ASSERT_TRUE(v.ok()) << v.status().message();
    ExpectSeries(v.value(), s, Rescaled(s));
  }
}

TEST_F(ScanFormats, IrregularStacksAreRefusedWithTheReason) {
  std::vector<std::pair<SeriesSpec, std::string>> cases;
  SeriesSpec s;
  s.skip = 4;
  cases.push_back({s, "uneven slice positions"});
  s = SeriesSpec(), s.duplicate = 3;
  cases.push_back({s, "two slices at the same position"});
  s = SeriesSpec(), s.tilt = 0.3;
  cases.push_back({s, "gantry tilt"});
  s = SeriesSpec(), s.other_size = 2;
  cases.push_back({s, "mixed slice sizes"});
  s = SeriesSpec(), s.nz = 1;
  cases.push_back({s, "is one 2-D image"});
  int n = 0;
  for (const auto& [spec, message] : cases) {
    SCOPED_TRACE(message);
    const std::string dir = dir_ + "/" + std::to_string(n++);
    WriteSeries(dir, spec);
    auto v = ReadVolumeFile(dir);
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.status().message().find(message), std::string::npos) << v.status().message();
    EXPECT_EQ(v.status().message().rfind(dir, 0), 0u) << "names the folder: " << v.status().message();
  }
  fs::create_directories(dir_ + "/empty");
  std::ofstream(dir_ + "/empty/notes.txt") << "not DICOM";
  auto v = ReadVolumeFile(dir_ + "/empty");
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.status().message().find("no DICOM image files"), std::string::npos) << v.status().message();
}

// A transfer syntax GDCM has no decoder for (MPEG-2 video; the fuzz corpus's seed, written by
// tests/fuzz/make_seeds.py): refused naming it.
TEST_F(ScanFormats, AnUndecodableTransferSyntaxIsRefusedByName) {
  std::ifstream in(std::string(PCUBE_SOURCE_DIR) + "/tests/fuzz/corpus/dicom/seed-mpeg2", std::ios::binary);
  ASSERT_TRUE(in) << "seed-mpeg2 missing";
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string mark = "\n@@file@@\n";
  std::size_t start = 0;
  for (int i = 0; start <= all.size(); ++i) {
    const std::size_t end = std::min(all.find(mark, start), all.size());
    std::ofstream(dir_ + "/s" + std::to_string(i) + ".dcm", std::ios::binary) << all.substr(start, end - start);
    start = end + mark.size();
  }
  auto v = ReadVolumeFile(dir_);
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.status().message().find("GDCM cannot decode its pixel data (transfer syntax 1.2.840.10008.1.2.4.100, MPEG2"),
            std::string::npos)
      << v.status().message();
}

// Debian's pydicom test files: single 2-D slices, colour, multi-frame — each refused with what it is.
TEST_F(ScanFormats, PydicomsSingleImagesAreRefusedAsWhatTheyAre) {
  const std::string data = "/usr/lib/python3/dist-packages/pydicom/data/test_files";
  if (!fs::exists(data)) GTEST_SKIP() << data << " missing (python3-pydicom; tools/setup.sh installs it)";
  for (const auto& [file, message] :
       std::vector<std::pair<std::string, std::string>>{{"CT_small.dcm", "is one 2-D image"},
                                                        {"MR_small_jpeg_ls_lossless.dcm", "is one 2-D image"},
                                                        {"SC_rgb_rle.dcm", "(colour): pcube reads grey-level slices"},
                                                        {"rtdose.dcm", "a multi-frame image (Number of Frames 15)"}}) {
    SCOPED_TRACE(file);
    const std::string dir = dir_ + "/" + file;
    fs::create_directories(dir);
    fs::copy_file(data + "/" + file, dir + "/" + file);
    auto v = ReadVolumeFile(dir + "/" + file);
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.status().message().find(message), std::string::npos) << v.status().message();
  }
}

// A NIfTI-1 file written byte by byte: header, 4 bytes of extension flags, samples.
std::string WriteNifti(const std::string& path, const std::vector<short>& dim, short datatype, short bitpix, float slope, float inter,
                       std::size_t data_bytes) {
  nifti_1_header h{};
  h.sizeof_hdr = 348;
  for (std::size_t i = 0; i < dim.size() && i < 8; ++i) h.dim[i] = dim[i];
  h.datatype = datatype;
  h.bitpix = bitpix;
  for (int i = 0; i < 8; ++i) h.pixdim[i] = 1;
  h.pixdim[1] = 0.5f, h.pixdim[2] = 0.75f, h.pixdim[3] = 2;
  h.vox_offset = 352;
  h.scl_slope = slope;
  h.scl_inter = inter;
  std::memcpy(h.magic, "n+1", 4);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(&h), sizeof h);
  const char ext[4] = {0, 0, 0, 0};
  out.write(ext, 4);
  std::vector<char> data(data_bytes);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7 + 3);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  return path;
}

// 4-D int16, two volumes of 3 × 4 × 5, scaled by 2 and offset by −1.
std::string WriteTwoScaledVolumes(const std::string& path) {
  return WriteNifti(path, {4, 3, 4, 5, 2}, DT_INT16, 16, 2, -1, 3 * 4 * 5 * 2 * 2);
}

// A region of a NIfTI file (pcube_mpi's bricks): read whole, then cut — the whole volume's
// samples there, and the file's dims reported.
TEST_F(ScanFormats, ANiftiRegionIsTheWholeVolumesSamplesThere) {
  const std::string file = WriteTwoScaledVolumes(dir_ + "/region.nii");
  ReadOptions o;
  o.frame = 1;
  auto whole = ReadNifti(file, o);
  ASSERT_TRUE(whole.ok()) << whole.status().message();
  IndexBox box;
  box.lo = {1, 0, 2}, box.hi = {3, 3, 5};
  RegionRequest region;
  region.box = [&](const std::array<std::int64_t, 3>&) -> Result<IndexBox> { return box; };
  o.region = &region;
  auto part = ReadNifti(file, o);
  ASSERT_TRUE(part.ok()) << part.status().message();
  EXPECT_EQ(region.grid, whole->dims());
  ASSERT_EQ(part->dims(), (std::array<std::int64_t, 3>{2, 3, 3}));
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 2; ++i) EXPECT_EQ(part->At(i, j, k), whole->At(i + 1, j, k + 2));
}

TEST_F(ScanFormats, NiftiReadsOneVolumeScaledAndRefusesWhatItCannotHold) {
  // 4-D int16, two volumes, scaled: the second volume with --frame 1, as float32.
  const std::string good = WriteTwoScaledVolumes(dir_ + "/good.nii");
  ReadOptions o;
  o.frame = 1;
  auto v = ReadVolumeFile(good, o);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->type(), SampleType::kFloat32);
  EXPECT_EQ(v->dims(), (std::array<std::int64_t, 3>{3, 4, 5}));
  EXPECT_EQ(v->spacing(), (std::array<double, 3>{0.5, 0.75, 2}));
  const std::size_t first = 3 * 4 * 5 * 2;  // the second volume's first byte
  std::int16_t stored;
  const char b0 = static_cast<char>(first * 7 + 3), b1 = static_cast<char>((first + 1) * 7 + 3);
  const char bytes[2] = {b0, b1};
  std::memcpy(&stored, bytes, 2);
  EXPECT_EQ(v->At(0, 0, 0), 2.0 * stored - 1);
  o.frame = 2;
  auto out_of_range = ReadVolumeFile(good, o);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.status().message().find("--frame 2: the file holds 2 volumes"), std::string::npos);

  const std::vector<std::pair<std::string, std::string>> bad = {
      {WriteNifti(dir_ + "/short.nii", {3, 40, 40, 40}, DT_UINT8, 8, 0, 0, 1000), "truncated file?"},
      {WriteNifti(dir_ + "/huge.nii", {3, 30000, 30000, 30000}, DT_UINT8, 8, 0, 0, 100), "too large"},
      {WriteNifti(dir_ + "/flat.nii", {2, 16, 16}, DT_UINT8, 8, 0, 0, 256), "is not a volume"},
      {WriteNifti(dir_ + "/rgb.nii", {3, 4, 4, 4}, DT_RGB24, 24, 0, 0, 192), "is not a scalar pcube reads"},
      {WriteNifti(dir_ + "/five.nii", {5, 4, 4, 4, 1, 2}, DT_UINT8, 8, 0, 0, 128), "a 5-D image"},
  };
  for (const auto& [path, message] : bad) {
    SCOPED_TRACE(path);
    auto r = ReadVolumeFile(path);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find(message), std::string::npos) << r.status().message();
    EXPECT_EQ(r.status().message().rfind(path, 0), 0u) << "names the file: " << r.status().message();
  }
  std::ofstream(dir_ + "/garbage.nii") << "not a header at all";
  auto g = ReadVolumeFile(dir_ + "/garbage.nii");
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.status().message().find("not a readable NIfTI"), std::string::npos) << g.status().message();
}

}  // namespace
}  // namespace pcube
