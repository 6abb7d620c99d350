// Volume readers (NRRD, MetaImage, raw): every supported layout reads back the same samples,
// and every malformed file is rejected with a message that names the file and the problem.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <tuple>

#include "pcube/io.h"
#include "pcube/internal/synthetic.h"
#include "test_util.h"

namespace pcube {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> Bytes(const std::string& s) { return {s.begin(), s.end()}; }

void WriteFile(const std::string& path, const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b = {}) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(a.data()), static_cast<std::streamsize>(a.size()));
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// gzip (windowBits 31) or zlib (15) stream of the bytes.
std::vector<std::uint8_t> Deflate(const std::vector<std::uint8_t>& in, int window_bits) {
  z_stream zs{};
  deflateInit2(&zs, 6, Z_DEFLATED, window_bits, 8, Z_DEFAULT_STRATEGY);
  std::vector<std::uint8_t> out(deflateBound(&zs, in.size()) + 64);
  zs.next_in = const_cast<Bytef*>(in.data());
  zs.avail_in = static_cast<uInt>(in.size());
  zs.next_out = out.data();
  zs.avail_out = static_cast<uInt>(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// Samples of a 4×3×2 test volume as raw bytes of `type`, in the given byte order.
std::vector<std::uint8_t> Samples(SampleType type, bool big_endian, double* first = nullptr) {
  Volume v({4, 3, 2}, type, {1, 1, 1});
  for (int i = 0; i < 24; ++i) v.Set(i % 4, (i / 4) % 3, i / 12, type == SampleType::kInt16 ? 100 * i - 1000 : 7 * i + 3);
  if (first) *first = v.At(0, 0, 0);
  std::vector<std::uint8_t> raw(v.bytes(), v.bytes() + v.byte_size());
  const std::size_t b = SampleBytes(type);
  if (big_endian)
    for (std::size_t i = 0; i < raw.size(); i += b) std::reverse(raw.begin() + i, raw.begin() + i + b);
  return raw;
}

void ExpectSamples(const Volume& v, SampleType type) {
  ASSERT_EQ(v.dims(), (std::array<std::int64_t, 3>{4, 3, 2}));
  ASSERT_EQ(v.type(), type);
  for (int i = 0; i < 24; ++i) {
    const double expect = type == SampleType::kInt16 ? 100 * i - 1000 : 7 * i + 3;
    EXPECT_EQ(v.At(i % 4, (i / 4) % 3, i / 12), expect);
  }
}

std::string NrrdHeader(const std::string& type, const std::string& encoding, const std::string& endian,
                       const std::string& extra = "") {
  return "NRRD0004\n# test\ntype: " + type + "\ndimension: 3\nsizes: 4 3 2\nspacings: 0.5 0.5 2\n" +
         (endian.empty() ? "" : "endian: " + endian + "\n") + "encoding: " + encoding + "\n" + extra + "\n";
}

class ReaderTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  // Expects the read to fail with a message naming `file` and containing `problem`.
  template <typename R>
  void ExpectError(const R& result, const std::string& file, const std::string& problem) {
    ASSERT_FALSE(result.ok()) << "expected an error about '" << problem << "'";
    EXPECT_NE(result.status().message().find(file), std::string::npos) << result.status().message();
    EXPECT_NE(result.status().message().find(problem), std::string::npos) << result.status().message();
  }
  std::string dir_;
};

TEST_F(ReaderTest, NrrdAttachedRawGzipAsciiBothEndians) {
  struct Case {
    SampleType type;
    std::string nrrd_type, encoding, endian;
  };
  const Case cases[] = {{SampleType::kUInt8, "uchar", "raw", ""},      {SampleType::kUInt16, "unsigned short", "raw", "little"},
                        {SampleType::kUInt16, "uint16", "raw", "big"}, {SampleType::kInt16, "short", "gzip", "big"},
                        {SampleType::kInt16, "int16", "gz", "little"}, {SampleType::kFloat32, "float", "gzip", "little"},
                        {SampleType::kFloat32, "float", "raw", "big"}};
  int n = 0;
  for (const Case& c : cases) {
    const bool big = c.endian == "big";
    std::vector<std::uint8_t> data = Samples(c.type, big);
    if (c.encoding != "raw") data = Deflate(data, 31);
    const std::string path = Path("v" + std::to_string(n++) + ".nrrd");
    WriteFile(path, Bytes(NrrdHeader(c.nrrd_type, c.encoding, c.endian)), data);
    auto v = ReadNrrd(path);
    ASSERT_TRUE(v.ok()) << v.status().message();
    ExpectSamples(v.value(), c.type);
    EXPECT_EQ(v->spacing(), (std::array<double, 3>{0.5, 0.5, 2}));
  }
  // ASCII encoding.
  std::string text;
  for (int i = 0; i < 24; ++i) text += std::to_string(7 * i + 3) + (i % 4 == 3 ? "\n" : " ");
  WriteFile(Path("a.nrrd"), Bytes(NrrdHeader("ushort", "ascii", "")), Bytes(text));
  auto v = ReadNrrd(Path("a.nrrd"));
  ASSERT_TRUE(v.ok()) << v.status().message();
  ExpectSamples(v.value(), SampleType::kUInt16);
}

TEST_F(ReaderTest, NrrdDetachedHeaderAndSpaceDirections) {
  WriteFile(Path("data.raw"), Samples(SampleType::kUInt16, false));
  WriteFile(Path("v.nhdr"), Bytes("NRRD0005\ntype: ushort\ndimension: 3\nsizes: 4 3 2\n"
                                  "space directions: (0,0,1.5) (2,0,0) (0,3,4)\nendian: little\nencoding: raw\n"
                                  "data file: data.raw\n"));
  auto v = ReadVolumeFile(Path("v.nhdr"));
  ASSERT_TRUE(v.ok()) << v.status().message();
  ExpectSamples(v.value(), SampleType::kUInt16);
  EXPECT_EQ(v->spacing(), (std::array<double, 3>{1.5, 2, 5}));
}

TEST_F(ReaderTest, NrrdSkipsAndAsciiRangesFollowTheSpec) {
  // byte skip: -1 takes the data from the file's last bytes (whatever precedes them); line skip N
  // skips exactly N lines of the data file; then byte skip N exactly N bytes.
  const auto samples = Samples(SampleType::kUInt16, false);
  auto detached = [&](const std::string& name, const std::string& before, const std::string& skips) {
    WriteFile(Path(name + ".raw"), Bytes(before), samples);
    WriteFile(Path(name + ".nhdr"), Bytes("NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 3 2\nendian: little\n"
                                          "encoding: raw\n" +
                                          skips + "data file: " + name + ".raw\n"));
    auto v = ReadNrrd(Path(name + ".nhdr"));
    ASSERT_TRUE(v.ok()) << v.status().message();
    ExpectSamples(v.value(), SampleType::kUInt16);
  };
  detached("tail", "junk before the samples\n", "byte skip: -1\n");
  detached("lines", "line one\nline two\nXY", "line skip: 2\nbyte skip: 2\n");
  // ASCII samples: each type's extremes are accepted, one beyond them is refused.
  struct Range {
    const char* type;
    long long lo, hi;
  };
  for (const Range& r : {Range{"uchar", 0, 255}, Range{"ushort", 0, 65535}, Range{"short", -32768, 32767}}) {
    for (int beyond = 0; beyond < 3; ++beyond) {
      std::string text;
      for (int i = 0; i < 24; ++i) {
        long long v = i % 2 ? r.hi : r.lo;
        if (i == 5 && beyond == 1) v = r.hi + 1;
        if (i == 6 && beyond == 2) v = r.lo - 1;
        text += std::to_string(v) + " ";
      }
      const std::string path = Path(std::string(r.type) + std::to_string(beyond) + ".nrrd");
      WriteFile(path, Bytes(NrrdHeader(r.type, "ascii", "")), Bytes(text));
      auto v = ReadNrrd(path);
      if (beyond == 0) {
        ASSERT_TRUE(v.ok()) << v.status().message();
        EXPECT_EQ(v->At(0, 0, 0), static_cast<double>(r.lo));
        EXPECT_EQ(v->At(1, 0, 0), static_cast<double>(r.hi));
      } else {
        ExpectError(v, path, beyond == 1 ? "ascii sample 5" : "ascii sample 6");
        EXPECT_NE(v.status().message().find("is outside the range of"), std::string::npos) << v.status().message();
      }
    }
  }
}

TEST_F(ReaderTest, MetaImageElementSizeGivesTheSpacingWhenNoElementSpacing) {
  WriteFile(Path("s.mha"),
            Bytes("ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementSize = 0.7 0.8 2.5\n"
                  "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n"),
            Samples(SampleType::kUInt8, false));
  auto v = ReadMetaImage(Path("s.mha"));
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->spacing(), (std::array<double, 3>{0.7, 0.8, 2.5}));
  ExpectSamples(v.value(), SampleType::kUInt8);
}

TEST_F(ReaderTest, DetachedDataOutsideTheHeadersFolderNeedsPermission) {
  fs::create_directories(Path("sub"));
  WriteFile(Path("secret.raw"), Samples(SampleType::kUInt8, false));
  const std::string header = Path("sub/v.nhdr");
  WriteFile(header, Bytes("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: raw\ndata file: ../secret.raw\n"));
  ExpectError(ReadNrrd(header), header, "outside the header's folder");
  WriteFile(Path("sub/abs.nhdr"),
            Bytes("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 3 2\nencoding: raw\ndata file: " + Path("secret.raw") + "\n"));
  ExpectError(ReadNrrd(Path("sub/abs.nhdr")), Path("sub/abs.nhdr"), "outside the header's folder");
  ReadOptions allow;
  allow.allow_outside_data_files = true;
  auto v = ReadNrrd(header, allow);
  ASSERT_TRUE(v.ok()) << v.status().message();
  ExpectSamples(v.value(), SampleType::kUInt8);
  WriteFile(Path("sub/v.mhd"), Bytes("NDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\nElementDataFile = ../secret.raw\n"));
  ExpectError(ReadMetaImage(Path("sub/v.mhd")), Path("sub/v.mhd"), "outside the header's folder");
}

TEST_F(ReaderTest, NrrdErrorsNameTheFileAndTheProblem) {
  const auto raw16 = Samples(SampleType::kUInt16, false);
  auto check = [&](const std::string& name, const std::string& header, const std::vector<std::uint8_t>& data,
                   const std::string& problem) {
    const std::string path = Path(name);
    WriteFile(path, Bytes(header), data);
    ExpectError(ReadNrrd(path), path, problem);
  };
  check("trunc.nrrd", NrrdHeader("ushort", "raw", "little"), {raw16.begin(), raw16.begin() + 40}, "truncated");
  auto gz = Deflate(raw16, 31);
  check("trunc-gz.nrrd", NrrdHeader("ushort", "gzip", "little"), {gz.begin(), gz.begin() + gz.size() / 2}, "truncated");
  check("corrupt-gz.nrrd", NrrdHeader("ushort", "gzip", "little"), Bytes("this is not a gzip stream at all"), "corrupt");
  auto big = Deflate(std::vector<std::uint8_t>(1000, 7), 31);
  check("long-gz.nrrd", NrrdHeader("ushort", "gzip", "little"), big, "more than");
  check("overflow.nrrd",
        "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4000000000 4000000000 4000000000\nendian: little\nencoding: raw\n\n", raw16,
        "too large");
  check("negative.nrrd", "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 -3 2\nendian: little\nencoding: raw\n\n", raw16, "sizes");
  check("type.nrrd", NrrdHeader("double", "raw", "little"), raw16, "unsupported type 'double'");
  check("enc.nrrd", NrrdHeader("ushort", "bzip2", "little"), raw16, "unsupported encoding 'bzip2'");
  check("notype.nrrd", "NRRD0004\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\n\n", raw16, "missing field 'type'");
  check("nosizes.nrrd", "NRRD0004\ntype: ushort\ndimension: 3\nendian: little\nencoding: raw\n\n", raw16, "missing field 'sizes'");
  check("noenc.nrrd", "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 3 2\nendian: little\n\n", raw16, "missing field 'encoding'");
  check("noendian.nrrd", "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n\n", raw16, "missing field 'endian'");
  check("dim.nrrd", "NRRD0004\ntype: ushort\ndimension: 2\nsizes: 4 6\nendian: little\nencoding: raw\n\n", raw16, "dimension 2");
  check("magic.nrrd", "PNG\n", {}, "not a NRRD file");
  check("spacing.nrrd",
        NrrdHeader("ushort", "raw", "little", "spacings: 1 0 1\n")
            .replace(NrrdHeader("ushort", "raw", "little").find("spacings: 0.5 0.5 2\n"), 20, ""),
        raw16, "spacing");
  check("line.nrrd", "NRRD0004\ntype ushort\n\n", raw16, "malformed header line");
  // NaN and Inf in float data.
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    auto f = Samples(SampleType::kFloat32, false);
    std::memcpy(&f[4 * 13], &bad, 4);  // voxel (1, 0, 1)
    check(std::isnan(bad) ? "nan.nrrd" : "inf.nrrd", NrrdHeader("float", "raw", "little"), f,
          std::string(std::isnan(bad) ? "NaN" : "Inf") + " sample at voxel (1, 0, 1)");
  }
  ExpectError(ReadNrrd(Path("missing.nrrd")), Path("missing.nrrd"), "file not found");
  ExpectError(ReadNrrd(dir_), dir_, "not a regular file");
}

TEST_F(ReaderTest, HugeDeclaredSizesFailBeforeAnyAllocation) {
  // 2³³ declared voxels (8 GiB at 8 bits, 16 GiB at 16) against a few bytes of data: every
  // encoding must notice the shortfall from the file's real size first. Had a reader allocated
  // what the header claims, this test would take gigabytes or fail with "out of memory".
  const std::string sizes = "sizes: 2048 2048 2048\n";
  auto header = [&](const std::string& type, const std::string& enc) {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\n" + sizes + "endian: little\nencoding: " + enc + "\n\n";
  };
  const std::vector<std::uint8_t> tiny(64, 1);
  struct Case {
    std::string name, text;
    std::vector<std::uint8_t> data;
    std::string problem;
  } cases[] = {
      {"raw.nrrd", header("uchar", "raw"), tiny, "truncated data"},
      {"ascii.nrrd", header("ushort", "ascii"), Bytes("1 2 3 4 5 6 7 8"), "ascii data too short"},
      {"gzip.nrrd", header("ushort", "gzip"), Deflate(tiny, 31), "truncated data: decompressed 64 bytes"},
      {"skip.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\n" + sizes + "encoding: raw\nbyte skip: -1\n\n", tiny, "truncated data"},
      {"local.mha", "ObjectType = Image\nNDims = 3\nDimSize = 2048 2048 2048\nElementType = MET_USHORT\nElementDataFile = LOCAL\n",
       tiny, "truncated data"},
      {"zlib.mha",
       "ObjectType = Image\nNDims = 3\nDimSize = 2048 2048 2048\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = "
       "LOCAL\n",
       Deflate(tiny, 15), "truncated data"},
  };
  for (const Case& c : cases) {
    const std::string path = Path(c.name);
    WriteFile(path, Bytes(c.text), c.data);
    ExpectError(ReadVolumeFile(path), path, c.problem);
  }
}

TEST_F(ReaderTest, MetaImageLocalDetachedCompressedBigEndian) {
  const std::string common = "ObjectType = Image\nNDims = 3\nDimSize = 4 3 2\nElementSpacing = 0.5 0.5 2\n";
  WriteFile(Path("a.mha"), Bytes(common + "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n"), Samples(SampleType::kUInt8, false));
  WriteFile(Path("b.raw"), Samples(SampleType::kUInt16, true));
  WriteFile(Path("b.mhd"), Bytes(common + "ElementType = MET_USHORT\nElementByteOrderMSB = True\nElementDataFile = b.raw\n"));
  const auto z = Deflate(Samples(SampleType::kInt16, false), 15);
  WriteFile(Path("c.mha"),
            Bytes(common + "ElementType = MET_SHORT\nCompressedData = True\nCompressedDataSize = " + std::to_string(z.size()) +
                  "\nElementDataFile = LOCAL\n"),
            z);
  WriteFile(Path("d.mha"), Bytes(common + "ElementType = MET_FLOAT\nBinaryDataByteOrderMSB = False\nElementDataFile = LOCAL\n"),
            Samples(SampleType::kFloat32, false));
  const std::pair<const char*, SampleType> files[] = {
      {"a.mha", SampleType::kUInt8}, {"b.mhd", SampleType::kUInt16}, {"c.mha", SampleType::kInt16}, {"d.mha", SampleType::kFloat32}};
  for (const auto& [name, type] : files) {
    auto v = ReadVolumeFile(Path(name));
    ASSERT_TRUE(v.ok()) << v.status().message();
    ExpectSamples(v.value(), type);
    EXPECT_EQ(v->spacing(), (std::array<double, 3>{0.5, 0.5, 2}));
  }
}

TEST_F(ReaderTest, MetaImageErrorsNameTheFileAndTheProblem) {
  auto check = [&](const std::string& name, const std::string& header, const std::vector<std::uint8_t>& data,
                   const std::string& problem) {
    const std::string path = Path(name);
    WriteFile(path, Bytes(header), data);
    ExpectError(ReadMetaImage(path), path, problem);
  };
  const auto u8 = Samples(SampleType::kUInt8, false);
  check("nodims.mha", "NDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", u8, "missing field 'DimSize'");
  check("type.mha", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_DOUBLE\nElementDataFile = LOCAL\n", u8,
        "unsupported ElementType 'MET_DOUBLE'");
  check("trunc.mha", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", {u8.begin(), u8.begin() + 10},
        "truncated");
  check("nofile.mha", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\n", u8, "missing field 'ElementDataFile'");
  check("ndims.mha", "NDims = 2\nDimSize = 4 6\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", u8, "NDims 2");
  check("huge.mha", "NDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", u8, "too large");
  auto f = Samples(SampleType::kFloat32, false);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&f[0], &nan, 4);
  check("nan.mha", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n", f,
        "NaN sample at voxel (0, 0, 0)");
  check("zlib.mha", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n",
        Bytes("garbage garbage"), "corrupt");
  check("missing.mhd", "NDims = 3\nDimSize = 4 3 2\nElementType = MET_UCHAR\nElementDataFile = nothere.raw\n", {},
        "nothere.raw' not found");
}

TEST_F(ReaderTest, RawNeedsAnExactlyMatchingSize) {
  WriteFile(Path("v.raw"), Samples(SampleType::kInt16, true));
  RawLayout layout;
  layout.dims = {4, 3, 2};
  layout.type = SampleType::kInt16;
  layout.big_endian = true;
  layout.spacing = {1, 2, 3};
  auto v = ReadRaw(Path("v.raw"), layout);
  ASSERT_TRUE(v.ok()) << v.status().message();
  ExpectSamples(v.value(), SampleType::kInt16);
  EXPECT_EQ(v->spacing(), (std::array<double, 3>{1, 2, 3}));
  layout.dims = {4, 3, 3};
  ExpectError(ReadRaw(Path("v.raw"), layout), Path("v.raw"), "does not match --dims 4,3,3");
  layout.dims = {4, 3, 2};
  layout.spacing = {1, -1, 1};
  ExpectError(ReadRaw(Path("v.raw"), layout), Path("v.raw"), "spacing must be positive");
  EXPECT_FALSE(ReadVolumeFile(Path("v.raw")).ok());  // no header: needs --dims
}

TEST(NrrdWriter, KeyValuesCannotForgeHeaderFields) {
  // A key/value line break would end the header or add fields: NrrdFloatHeader writes it as
  // a space, so a value holding "\nsizes: 9 9 9" stays inside its own line.
  const std::string dir = test::TempDir("NrrdWriterForge");
  const std::string path = dir + "/f.nrrd";
  const std::vector<float> data = {1.5f, -2.0f};
  ASSERT_TRUE(WriteNrrdFloat(path, {2, 1, 1}, data, {{"pcube_note", "a\nsizes: 9 9 9\r\nencoding: ascii"}}).ok());
  auto v = ReadNrrd(path);
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->dims(), (std::array<std::int64_t, 3>{2, 1, 1}));
  EXPECT_EQ(v->At(0, 0, 0), 1.5);
  EXPECT_EQ(v->At(1, 0, 0), -2.0);
  std::ifstream in(path, std::ios::binary);
  std::string header((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  header = header.substr(0, header.find("\n\n"));
  EXPECT_NE(header.find("pcube_note:=a sizes: 9 9 9  encoding: ascii"), std::string::npos) << header;
  fs::remove_all(dir);
}

TEST(VolumeSamples, SetRoundsToNearestAndClampsToTheType) {
  Volume u8({3, 1, 1}, SampleType::kUInt8, {1, 1, 1});
  u8.Set(0, 0, 0, 2.6), u8.Set(1, 0, 0, -3), u8.Set(2, 0, 0, 300.4);
  EXPECT_EQ(u8.At(0, 0, 0), 3);
  EXPECT_EQ(u8.At(1, 0, 0), 0);
  EXPECT_EQ(u8.At(2, 0, 0), 255);
  Volume u16({2, 1, 1}, SampleType::kUInt16, {1, 1, 1});
  u16.Set(0, 0, 0, 1000.5), u16.Set(1, 0, 0, 70000);
  EXPECT_EQ(u16.At(0, 0, 0), 1001);  // halves away from zero (std::lround)
  EXPECT_EQ(u16.At(1, 0, 0), 65535);
  Volume i16({2, 1, 1}, SampleType::kInt16, {1, 1, 1});
  i16.Set(0, 0, 0, -2.6), i16.Set(1, 0, 0, -40000);
  EXPECT_EQ(i16.At(0, 0, 0), -3);
  EXPECT_EQ(i16.At(1, 0, 0), -32768);
  Volume f32({1, 1, 1}, SampleType::kFloat32, {1, 1, 1});
  f32.Set(0, 0, 0, 0.1);
  EXPECT_EQ(f32.At(0, 0, 0), static_cast<double>(0.1f));
  EXPECT_EQ(f32.AtClamped(-5, 3, 9), static_cast<double>(0.1f));
}

TEST(Png, EncodesEveryPixelInRowOrder) {
  // A 5×3 image whose pixels encode their own position decodes (by libpng) to itself.
  std::vector<std::uint8_t> rgb(5 * 3 * 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x)
      for (int c = 0; c < 3; ++c) rgb[3 * (y * 5 + x) + c] = static_cast<std::uint8_t>(80 * c + 16 * y + x);
  auto png = EncodePng(5, 3, rgb.data(), rgb.size());
  ASSERT_TRUE(png.ok()) << png.status().message();
  int w = 0, h = 0;
  EXPECT_EQ(test::DecodePng(std::string(png->begin(), png->end()), &w, &h), rgb);
  EXPECT_EQ(w, 5);
  EXPECT_EQ(h, 3);
  EXPECT_FALSE(EncodePng(5, 3, rgb.data(), rgb.size() - 1).ok());
  EXPECT_FALSE(EncodePng(0, 3, rgb.data(), 0).ok());
}

TEST(Builtins, MarschnerLobbFollowsTheStandardDefinition) {
  // ρ(x,y,z) = (1 - sin(πz/2) + α(1 + cos(2π fM cos(πr/2)))) / (2(1 + α)), fM = 6, α = 0.25.
  EXPECT_NEAR(MarschnerLobb(0, 0, 0), (1 + 0.25 * 2) / 2.5, 1e-15);
  EXPECT_NEAR(MarschnerLobb(1, 0, 1), (1 - 1 + 0.25 * (1 + std::cos(2 * M_PI * 6 * std::cos(M_PI / 2)))) / 2.5, 1e-15);
  // Off the axis and away from r = 0 and r = 1, where fM matters (values from the definition in
  // double precision; fM = 5 or 7 gives 0.402/0.595 at the first point).
  EXPECT_NEAR(MarschnerLobb(0.5, 0, 0), 0.5046223450489282, 1e-12);
  EXPECT_NEAR(MarschnerLobb(0.3, -0.4, 0.5), 0.22177963257430927, 1e-12);
  EXPECT_NEAR(MarschnerLobb(-0.2, 0.7, -0.3), 0.5819740997078758, 1e-12);
  const Volume v = MakeMarschnerLobb(41);
  EXPECT_EQ(v.dims()[0], 41);
  EXPECT_EQ(v.type(), SampleType::kFloat32);
  // Sample i at -1 + 2i/(N-1): voxel 20 is the origin, voxel 40 is +1.
  EXPECT_NEAR(v.At(20, 20, 20), MarschnerLobb(0, 0, 0), 1e-7);
  EXPECT_NEAR(v.At(40, 3, 7), MarschnerLobb(1, -1 + 6.0 / 40, -1 + 14.0 / 40), 1e-7);
  EXPECT_TRUE(MakeBuiltin("ml:16").ok());
  EXPECT_EQ(MakeBuiltin("ml:16")->dims()[2], 16);
  EXPECT_FALSE(MakeBuiltin("ml:1").ok());
  EXPECT_FALSE(MakeBuiltin("ml:x").ok());
  EXPECT_FALSE(MakeBuiltin("cube").ok());
  auto blocks = MakeBuiltin("blocks");
  ASSERT_TRUE(blocks.ok());
  const VolumeStats s = ComputeStats(blocks.value());
  EXPECT_EQ(s.min, 0);
  EXPECT_EQ(s.max, 255);
  EXPECT_EQ(BuiltinIsovalue("blocks:20"), 100);
}

}  // namespace
}  // namespace pcube

namespace pcube {
namespace {

TEST(OutputFiles, TemporaryFilesFollowNoLinkAndReplaceOnlyTheTarget) {
  namespace fs = std::filesystem;
  const std::string dir = test::TempDir("OutputFilesNoLink");
  const std::string victim = dir + "/victim", out = dir + "/o.png";
  std::ofstream(victim) << "precious";
  // Links at the names an earlier pcube used for its temporary file (o.png.tmp-PID) and at
  // other plausible ones: a write must never go through them.
  fs::create_symlink(victim, out + ".tmp-" + std::to_string(::getpid()));
  fs::create_symlink(victim, out + ".pcube-tmp-XXXXXX");
  ASSERT_TRUE(WriteFileAtomic(out, {'n', 'e', 'w'}).ok());
  std::ifstream in(victim);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "precious");
  std::ifstream written(out);
  std::string now((std::istreambuf_iterator<char>(written)), std::istreambuf_iterator<char>());
  EXPECT_EQ(now, "new");
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    files += e.path().filename().string().find("pcube-tmp-XXXXXX") == std::string::npos;
  EXPECT_EQ(files, 3u);  // victim, o.png and the old-style link: no temporary left
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pcube

namespace pcube {
namespace {

TEST(Volume, BorrowedSamplesAreSharedCheckedAndKeptAlive) {
  auto samples = std::make_shared<std::vector<std::uint16_t>>(2 * 3 * 4);
  for (std::size_t i = 0; i < samples->size(); ++i) (*samples)[i] = static_cast<std::uint16_t>(7 * i);
  const std::size_t bytes = samples->size() * 2;
  std::weak_ptr<std::vector<std::uint16_t>> watch = samples;
  {
    auto v = Volume::Borrow({2, 3, 4}, SampleType::kUInt16, {1, 1, 1}, samples->data(), bytes, samples);
    ASSERT_TRUE(v.ok()) << v.status().message();
    EXPECT_TRUE(v->borrowed());
    EXPECT_EQ(v->bytes(), reinterpret_cast<std::uint8_t*>(samples->data()));  // no copy
    EXPECT_EQ(v->At(1, 2, 3), 7.0 * (1 + 2 * (2 + 3 * 3)));
    const Volume copy = v.value();  // shares the samples
    EXPECT_EQ(copy.bytes(), v->bytes());
    samples.reset();
    EXPECT_FALSE(watch.expired());  // the volumes keep them alive
    EXPECT_EQ(copy.At(1, 0, 0), 7.0);
  }
  EXPECT_TRUE(watch.expired());  // and let them go with the last one
  std::vector<std::uint16_t> other(24);
  for (const auto& [dims, size, offset, why] : {std::tuple{std::array<std::int64_t, 3>{2, 3, 4}, std::size_t{46}, 0, "size"},
                                                {{2, 3, 4}, std::size_t{48}, 1, "aligned"},
                                                {{0, 3, 4}, std::size_t{0}, 0, "at least 1"},
                                                {{1LL << 40, 1LL << 40, 4}, std::size_t{48}, 0, "size"}}) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(other.data()) + offset;
    auto v = Volume::Borrow(dims, SampleType::kUInt16, {1, 1, 1}, p, size, nullptr);
    ASSERT_FALSE(v.ok()) << why;
    EXPECT_NE(v.status().message().find(why), std::string::npos) << v.status().message();
  }
}

TEST(Volume, CopiesOfOwnedSamplesAreTheirOwn) {
  Volume a({2, 2, 2}, SampleType::kFloat32, {1, 1, 1});
  a.Set(1, 1, 1, 3.5);
  Volume b = a;
  EXPECT_NE(b.bytes(), a.bytes());
  b.Set(1, 1, 1, 9);
  EXPECT_EQ(a.At(1, 1, 1), 3.5);
  EXPECT_EQ(b.At(1, 1, 1), 9);
  Volume c;
  c = b;
  c.Set(0, 0, 0, 1);
  EXPECT_EQ(b.At(0, 0, 0), 0);
  const std::uint8_t* before = c.bytes();
  Volume d = std::move(c);  // a move keeps the buffer
  EXPECT_EQ(d.bytes(), before);
  EXPECT_EQ(d.At(1, 1, 1), 9);
}

}  // namespace
}  // namespace pcube
