// SPDX-License-Identifier: MIT
#pragma once
/// \file compressed_text.hpp
/// Text input that reads gzip (.gz) and xz (.xz) files transparently, chosen by the file's first bytes
/// (its magic number), never by its name: a plain file is returned as it is, a compressed one
/// decompressed whole into memory. Formats neither zlib nor liblzma read (Unix compress `.Z`, bzip2, zip)
/// and Hatanaka-compressed RINEX (`COMPACT RINEX FORMAT`, `.crx` / `.??d`, also inside a .gz) are
/// refused with a message naming the file and the tool that converts it.
///
/// This header, unlike the rest of canyon's readers, needs zlib and liblzma: link canyon::io_compressed
/// (find_package(canyon COMPONENTS io_compressed)). The readers of canyon::io take the decompressed
/// text through their parse_* / CsvReader(name, text) entry points.

#include <canyon/io/csv.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <lzma.h>
#include <zlib.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace canyon::io {

/// How a file's bytes are encoded, from its first bytes.
enum class TextEncoding { Plain, Gzip, Xz, UnixCompress, Bzip2, Zip };

/// The encoding of a file starting with `head` (its first bytes; 6 are enough): gzip 1F 8B, xz
/// FD '7zXZ' 00, Unix compress 1F 9D, bzip2 'BZh', zip 'PK' 03 04; anything else is Plain.
inline TextEncoding detect_text_encoding(std::string_view head) {
  const auto at = [&](std::size_t i) { return i < head.size() ? static_cast<unsigned char>(head[i]) : 0u; };
  if (at(0) == 0x1F && at(1) == 0x8B) return TextEncoding::Gzip;
  if (head.substr(0, 6) == std::string_view("\xFD" "7zXZ\0", 6)) return TextEncoding::Xz;
  if (at(0) == 0x1F && at(1) == 0x9D) return TextEncoding::UnixCompress;
  if (head.substr(0, 3) == "BZh") return TextEncoding::Bzip2;
  if (head.substr(0, 4) == std::string_view("PK\x03\x04", 4)) return TextEncoding::Zip;
  return TextEncoding::Plain;
}

/// Largest decompressed text accepted by default (4 GiB): far above any observation or navigation file,
/// low enough that a decompression bomb fails with a message instead of exhausting memory.
inline constexpr std::size_t kMaxDecompressedBytes = std::size_t{1} << 32;

namespace detail {

/// Appends `chunk` bytes to `out`, refusing to grow past `max_bytes`.
inline void append_bounded(std::string& out, const unsigned char* chunk, std::size_t n, std::size_t max_bytes,
                           const std::string& name, const char* format) {
  if (out.size() + n > max_bytes)
    throw Error(name + ": " + format + " data decompresses to more than " + std::to_string(max_bytes) +
                " bytes; refused (decompress it yourself if the file really is this large)");
  out.append(reinterpret_cast<const char*>(chunk), n);
}

/// gzip (one or several concatenated members, as `cat a.gz b.gz` makes) to text.
inline std::string gunzip(std::string_view data, const std::string& name, std::size_t max_bytes) {
  if (data.size() > 0xFFFFFFFFu) throw Error(name + ": gzip file larger than 4 GiB; decompress it with `gzip -d`");
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 16) != Z_OK) throw Error(name + ": cannot start the gzip decoder");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&zs};
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  std::string out;
  unsigned char buf[1 << 16];
  for (;;) {
    zs.next_out = buf;
    zs.avail_out = sizeof buf;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    if (rc == Z_BUF_ERROR)  // no progress possible: the input ended inside a member
      throw Error(name + ": truncated gzip data (the compressed stream ends before its end marker; " +
                  std::to_string(out.size()) + " bytes decompressed)");
    if (rc != Z_OK && rc != Z_STREAM_END)
      throw Error(name + ": corrupt gzip data: " + (zs.msg != nullptr ? zs.msg : "invalid stream"));
    append_bounded(out, buf, sizeof buf - zs.avail_out, max_bytes, name, "gzip");
    if (rc == Z_STREAM_END) {
      if (zs.avail_in == 0) return out;
      inflateReset(&zs);  // another member follows
    }
  }
}

/// xz (one or several concatenated streams) to text.
inline std::string unxz(std::string_view data, const std::string& name, std::size_t max_bytes) {
  lzma_stream zs = LZMA_STREAM_INIT;
  if (lzma_stream_decoder(&zs, UINT64_MAX, LZMA_CONCATENATED) != LZMA_OK)
    throw Error(name + ": cannot start the xz decoder");
  struct End {
    lzma_stream* z;
    ~End() { lzma_end(z); }
  } end{&zs};
  zs.next_in = reinterpret_cast<const std::uint8_t*>(data.data());
  zs.avail_in = data.size();
  std::string out;
  unsigned char buf[1 << 16];
  lzma_ret rc = LZMA_OK;
  while (rc == LZMA_OK) {
    zs.next_out = buf;
    zs.avail_out = sizeof buf;
    rc = lzma_code(&zs, LZMA_FINISH);
    append_bounded(out, buf, sizeof buf - zs.avail_out, max_bytes, name, "xz");
  }
  if (rc == LZMA_STREAM_END) return out;
  if (rc == LZMA_BUF_ERROR)
    throw Error(name + ": truncated xz data (the compressed stream ends early; " + std::to_string(out.size()) +
                " bytes decompressed)");
  throw Error(name + ": corrupt xz data (liblzma error " + std::to_string(static_cast<int>(rc)) + ")");
}

/// True if `text` starts with a Hatanaka (Compact RINEX) header line.
inline bool is_hatanaka(std::string_view text) {
  const std::size_t nl = text.find('\n');
  const std::string_view first = text.substr(0, nl == std::string_view::npos ? text.size() : nl);
  return first.find("COMPACT RINEX FORMAT") != std::string_view::npos ||
         first.find("CRINEX VERS") != std::string_view::npos;
}

}  // namespace detail

/// The text of a file whose bytes are `data` (`name` is what errors call it): decompressed if gzip or
/// xz, as it is if plain. Throws canyon::Error naming the file for corrupt or truncated data, for
/// text above `max_bytes`, for Unix compress, bzip2 and zip, and for Hatanaka-compressed RINEX.
inline std::string decompress_text(std::string data, const std::string& name,
                                   std::size_t max_bytes = kMaxDecompressedBytes) {
  switch (detect_text_encoding(std::string_view(data).substr(0, 8))) {
    case TextEncoding::Gzip: data = detail::gunzip(data, name, max_bytes); break;
    case TextEncoding::Xz: data = detail::unxz(data, name, max_bytes); break;
    case TextEncoding::UnixCompress:
      throw Error(name + ": Unix compress (.Z) is not supported; decompress it with `uncompress` or `gzip -d`");
    case TextEncoding::Bzip2: throw Error(name + ": bzip2 data is not supported; decompress it with `bunzip2`");
    case TextEncoding::Zip: throw Error(name + ": a zip archive is not supported; extract it with `unzip`");
    case TextEncoding::Plain: break;
  }
  if (data.size() > max_bytes)
    throw Error(name + ": larger than " + std::to_string(max_bytes) + " bytes; refused");
  if (detail::is_hatanaka(strip_bom(data)))
    throw Error(name + ": Hatanaka-compressed RINEX (COMPACT RINEX FORMAT) is not supported; convert it with "
                       "`CRX2RNX` (RNXCMP) to plain RINEX first");
  return data;
}

/// Reads the file `path` as text, decompressing gzip and xz (see decompress_text); errors name `path`.
inline std::string read_text_file_decompressed(const std::string& path,
                                               std::size_t max_bytes = kMaxDecompressedBytes) {
  return decompress_text(read_text_file(path), path, max_bytes);
}

/// CsvReader::open() for files that may be gzip or xz compressed.
inline CsvReader open_csv_decompressed(const std::string& path, CsvOptions options = {}) {
  return CsvReader(path, read_text_file_decompressed(path), options);
}

}  // namespace canyon::io
