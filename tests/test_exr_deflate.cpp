// The command line's zlib functions on libdeflate (cli/exr_deflate.h), linked into this test as into the
// command line: OpenEXR's ZIP blocks go through them (the call counter moves, the pixels come back), and
// they keep zlib's contracts: compress2's streams inflate with zlib's own inflate, uncompress reads
// zlib's own deflate streams, and a stream that does not fit, a bad level and bad data get zlib's codes.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <vector>

#include "bake/runtime/exr_io.h"
#include "cli/exr_deflate.h"
#include "tests/mesh_builders.h"

#ifdef AOBAKE_WITH_LIBDEFLATE
#include <zlib.h>
#endif

using namespace aobake;
namespace fs = std::filesystem;

#ifdef AOBAKE_WITH_LIBDEFLATE

namespace {

std::vector<uint8_t> noise(size_t n, uint64_t seed) {
  std::vector<uint8_t> b(n);
  for (auto& v : b) {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    v = uint8_t(seed >> 56);
  }
  return b;
}

std::vector<uint8_t> text(size_t n) {
  std::vector<uint8_t> b(n);
  for (size_t i = 0; i < n; ++i) b[i] = uint8_t("ambient occlusion "[i % 18] + (i / 1000) % 3);
  return b;
}

// zlib's streaming inflate, which this file does not replace.
std::vector<uint8_t> zlibInflate(const std::vector<uint8_t>& z, size_t expected) {
  std::vector<uint8_t> out(expected + 16);
  z_stream s{};
  EXPECT_EQ(inflateInit(&s), Z_OK);
  s.next_in = const_cast<Bytef*>(z.data());
  s.avail_in = uInt(z.size());
  s.next_out = out.data();
  s.avail_out = uInt(out.size());
  EXPECT_EQ(inflate(&s, Z_FINISH), Z_STREAM_END);
  out.resize(s.total_out);
  inflateEnd(&s);
  return out;
}

// zlib's streaming deflate.
std::vector<uint8_t> zlibDeflate(const std::vector<uint8_t>& b) {
  std::vector<uint8_t> out(compressBound(uLong(b.size())));
  z_stream s{};
  EXPECT_EQ(deflateInit(&s, 9), Z_OK);
  s.next_in = const_cast<Bytef*>(b.data());
  s.avail_in = uInt(b.size());
  s.next_out = out.data();
  s.avail_out = uInt(out.size());
  EXPECT_EQ(deflate(&s, Z_FINISH), Z_STREAM_END);
  out.resize(s.total_out);
  deflateEnd(&s);
  return out;
}

}  // namespace

TEST(ExrDeflate, OpenExrBlocksGoThroughLibdeflate) {
  EXPECT_EQ(cli::exrDeflateDescription().rfind("libdeflate ", 0), 0u) << cli::exrDeflateDescription();
  ExrImage img;
  img.width = 70, img.height = 45;  // blocks of 16 lines, the last one short
  img.channels = {"A", "B", "G", "R"};
  const std::vector<uint8_t> bits = noise(size_t(img.width) * img.height, 7);
  for (int c = 0; c < 4; ++c) {
    std::vector<float> p(size_t(img.width) * img.height);
    for (size_t i = 0; i < p.size(); ++i) p[i] = c == 0 ? 1.0f : float(i % 70) * 0.25f + float(c) + (c == 3 ? bits[i] * 1e-3f : 0.0f);
    img.planes.push_back(p);
  }
  const fs::path d = test::scratchDir("exr-deflate");
  const uint64_t before = cli::exrDeflateCalls();
  writeExr(d / "m.exr", img);
  const uint64_t written = cli::exrDeflateCalls();
  EXPECT_GE(written - before, 3u);  // one compress2 per block of 16 lines
  const ExrImage back = readExr(d / "m.exr");
  EXPECT_GE(cli::exrDeflateCalls() - written, 3u);  // one uncompress per block
  ASSERT_EQ(back.channels, img.channels);
  for (size_t c = 0; c < 4; ++c) EXPECT_EQ(back.planes[c], img.planes[c]) << img.channels[c];
}

TEST(ExrDeflate, Compress2WritesZlibStreamsAtEveryLevel) {
  for (const auto& input : {std::vector<uint8_t>{}, std::vector<uint8_t>{42}, text(100000), noise(70000, 3)})
    for (int level : {-1, 0, 1, 4, 6, 9}) {
      std::vector<uint8_t> z(compressBound(uLong(input.size())));
      uLongf n = uLongf(z.size());
      ASSERT_EQ(compress2(z.data(), &n, input.data(), uLong(input.size()), level), Z_OK) << level << " " << input.size();
      ASSERT_LE(n, z.size());
      z.resize(n);
      EXPECT_EQ(zlibInflate(z, input.size()), input) << level << " " << input.size();
      if (input.size() == 100000 && level > 0) {
        EXPECT_LT(n, 20000u) << level;  // it compresses
      }
    }
  const std::vector<uint8_t> t = text(5000);
  std::vector<uint8_t> z(compressBound(5000));
  uLongf n = uLongf(z.size());
  ASSERT_EQ(compress(z.data(), &n, t.data(), 5000), Z_OK);
  z.resize(n);
  EXPECT_EQ(zlibInflate(z, 5000), t);
}

TEST(ExrDeflate, Compress2RefusesWhatDoesNotFitAndBadLevels) {
  const std::vector<uint8_t> r = noise(70000, 5);
  std::vector<uint8_t> z(1000);
  uLongf n = uLongf(z.size());
  EXPECT_EQ(compress2(z.data(), &n, r.data(), uLong(r.size()), 4), Z_BUF_ERROR);
  n = uLongf(z.size());
  EXPECT_EQ(compress2(z.data(), &n, r.data(), 100, 10), Z_STREAM_ERROR);
  EXPECT_EQ(compress2(z.data(), &n, r.data(), 100, -2), Z_STREAM_ERROR);
}

TEST(ExrDeflate, UncompressReadsZlibStreamsAndRefusesBadOnes) {
  const std::vector<uint8_t> t = text(100000);
  const std::vector<uint8_t> z = zlibDeflate(t);
  std::vector<uint8_t> out(t.size());
  uLongf n = uLongf(out.size());
  ASSERT_EQ(uncompress(out.data(), &n, z.data(), uLong(z.size())), Z_OK);
  EXPECT_EQ(n, t.size());
  EXPECT_EQ(out, t);
  n = uLongf(t.size() - 1);
  EXPECT_EQ(uncompress(out.data(), &n, z.data(), uLong(z.size())), Z_BUF_ERROR);
  std::vector<uint8_t> bad = z;
  bad[bad.size() / 2] ^= 0xFF, bad[bad.size() / 2 + 1] ^= 0x55;
  n = uLongf(out.size());
  EXPECT_EQ(uncompress(out.data(), &n, bad.data(), uLong(bad.size())), Z_DATA_ERROR);
  n = uLongf(out.size());
  EXPECT_EQ(uncompress(out.data(), &n, z.data(), uLong(z.size() / 2)), Z_DATA_ERROR);  // cut short
}

#else

TEST(ExrDeflate, OpenExrBlocksGoThroughLibdeflate) {
  EXPECT_EQ(cli::exrDeflateDescription(), "zlib (built without libdeflate)");
  GTEST_SKIP() << "built without libdeflate (libdeflate-dev)";
}

#endif
