// Fuzz targets: each takes one input of arbitrary bytes and must neither crash, leak, hang nor
// trip a sanitizer, whatever the bytes are. Built twice: as libFuzzer programs (preset `fuzz`,
// clang) and into pcube_fuzz_replay, which runs the kept corpus and crashers as ctest cases in
// every build. See README "Fuzzing".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace pcube::fuzz {

// NRRD reader: the input is the file (written as in.nrrd). A line "@@data@@" splits it: what
// follows is written to d.raw beside it, for headers that name "data file: d.raw".
int FuzzNrrd(const std::uint8_t* data, std::size_t size);
// MetaImage reader: the same, as in.mhd (data file d.raw after "@@data@@").
int FuzzMetaImage(const std::uint8_t* data, std::size_t size);
// NIfTI reader: the input is the file (in.nii, or in.nii.gz when it starts with gzip's magic).
int FuzzNifti(const std::uint8_t* data, std::size_t size);
// DICOM reader: the input is up to 8 files of one folder, split by "@@file@@" lines, read as a
// series.
int FuzzDicom(const std::uint8_t* data, std::size_t size);
// Headerless raw reader: the first 8 bytes choose the layout (three sizes of 1..64, type,
// endian), the rest is the file.
int FuzzRaw(const std::uint8_t* data, std::size_t size);
// The command-line parser: the input is argv, one argument per line (after "pcube"); parses
// and validates every render option without loading or rendering anything.
int FuzzCommandLine(const std::uint8_t* data, std::size_t size);
// The render path (fuzz_render.cc): the bytes make a volume of at most 5³ extreme but finite
// samples, its spacings, an isovalue and the options; Renderer::Render must refuse it or return
// a frame that a double-precision check accepts.
int FuzzRender(const std::uint8_t* data, std::size_t size);

// A scratch folder for this process (removed at exit).
const std::string& ScratchFolder();

}  // namespace pcube::fuzz
