// SPDX-License-Identifier: MIT
// gzip and xz text read by content (io_compressed/compressed_text.hpp): round trips through zlib and
// liblzma's own encoders, concatenated members, the size bound, truncated and corrupt data, and the
// formats refused by name (Unix compress, Hatanaka RINEX, also inside gzip).
#include <gtest/gtest.h>

#include <lzma.h>
#include <zlib.h>

#include <string>

#include <canyon/io_compressed/compressed_text.hpp>

using namespace canyon;

namespace {

std::string gzip_of(const std::string& text) {
  z_stream zs{};
  EXPECT_EQ(deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&zs, text.size()) + 64, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  zs.avail_in = static_cast<uInt>(text.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  EXPECT_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

std::string xz_of(const std::string& text) {
  std::string out(lzma_stream_buffer_bound(text.size()), '\0');
  std::size_t pos = 0;
  EXPECT_EQ(lzma_easy_buffer_encode(6, LZMA_CHECK_CRC64, nullptr, reinterpret_cast<const std::uint8_t*>(text.data()),
                                    text.size(), reinterpret_cast<std::uint8_t*>(out.data()), &pos, out.size()),
            LZMA_OK);
  out.resize(pos);
  return out;
}

/// A text long enough to span several 64 KiB output chunks.
std::string sample_text() {
  std::string s;
  for (int i = 0; i < 20000; ++i) s += "line " + std::to_string(i) + " of a plain text file\n";
  return s;
}

std::string message_of(const std::string& data, const std::string& name, std::size_t max = io::kMaxDecompressedBytes) {
  try {
    io::decompress_text(data, name, max);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CompressedText, DetectsByMagicBytes) {
  EXPECT_EQ(io::detect_text_encoding(gzip_of("x")), io::TextEncoding::Gzip);
  EXPECT_EQ(io::detect_text_encoding(xz_of("x")), io::TextEncoding::Xz);
  EXPECT_EQ(io::detect_text_encoding(std::string("\x1F\x9D\x90", 3)), io::TextEncoding::UnixCompress);
  EXPECT_EQ(io::detect_text_encoding("BZh91AY"), io::TextEncoding::Bzip2);
  EXPECT_EQ(io::detect_text_encoding("     3.04           OBSERVATION DATA"), io::TextEncoding::Plain);
  EXPECT_EQ(io::detect_text_encoding(""), io::TextEncoding::Plain);
}

TEST(CompressedText, RoundTripsGzipXzAndPlain) {
  const std::string text = sample_text();
  EXPECT_EQ(io::decompress_text(gzip_of(text), "a.gz"), text);
  EXPECT_EQ(io::decompress_text(xz_of(text), "a.xz"), text);
  EXPECT_EQ(io::decompress_text(text, "a.txt"), text);
  // concatenated members (cat a.gz b.gz) and streams (cat a.xz b.xz) decompress to the concatenation
  EXPECT_EQ(io::decompress_text(gzip_of("first\n") + gzip_of("second\n"), "ab.gz"), "first\nsecond\n");
  EXPECT_EQ(io::decompress_text(xz_of("first\n") + xz_of("second\n"), "ab.xz"), "first\nsecond\n");
}

TEST(CompressedText, TruncatedCorruptAndOversizedDataNameTheFile) {
  const std::string text = sample_text();
  const std::string gz = gzip_of(text), xz = xz_of(text);
  EXPECT_NE(message_of(gz.substr(0, gz.size() / 2), "cut.gz").find("cut.gz: truncated gzip data"), std::string::npos);
  EXPECT_NE(message_of(gz.substr(0, gz.size() - 4), "tail.gz").find("tail.gz: truncated gzip data"), std::string::npos);
  EXPECT_NE(message_of(xz.substr(0, xz.size() / 2), "cut.xz").find("cut.xz: truncated xz data"), std::string::npos);
  std::string bad = gz;
  for (std::size_t i = 20; i < 200; ++i) bad[i] = static_cast<char>(0xFF);
  EXPECT_NE(message_of(bad, "bad.gz").find("bad.gz: corrupt gzip data"), std::string::npos);
  EXPECT_NE(message_of(gz, "big.gz", 1000).find("big.gz: gzip data decompresses to more than 1000 bytes"),
            std::string::npos);
  EXPECT_NE(message_of(xz, "big.xz", 1000).find("big.xz: xz data decompresses to more than 1000 bytes"),
            std::string::npos);
  EXPECT_EQ(io::decompress_text(gz, "fits.gz", text.size()), text);  // the bound itself is allowed
}

TEST(CompressedText, RefusesUnixCompressAndHatanakaByName) {
  EXPECT_EQ(message_of(std::string("\x1F\x9D\x90", 3), "n.Z"),
            "n.Z: Unix compress (.Z) is not supported; decompress it with `uncompress` or `gzip -d`");
  const std::string crx = "3.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE\n";
  EXPECT_NE(message_of(crx, "s.crx").find("s.crx: Hatanaka-compressed RINEX"), std::string::npos);
  EXPECT_NE(message_of(crx, "s.crx").find("CRX2RNX"), std::string::npos);
  EXPECT_NE(message_of(gzip_of(crx), "s.21d.gz").find("s.21d.gz: Hatanaka-compressed RINEX"), std::string::npos);
}
