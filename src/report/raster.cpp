// Raster primitives and PNG encoding (libdeflate, to memory).
#include "raster.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cstdlib>
#include <memory>

#include "wearmap/core/error.hpp"

namespace wearmap {
namespace {

// 5x7 glyphs, one row per byte, bit 4 = leftmost column.
struct Glyph {
  char c;
  uint8_t rows[7];
};
constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'m', {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}},
};

const Glyph* glyph(char c) {
  for (const auto& g : kFont)
    if (g.c == c) return &g;
  return nullptr;
}

}  // namespace

Raster::Raster(int w, int h, Rgb fill) : width(w), height(h), rgb(size_t(w) * size_t(h) * 3) {
  for (size_t i = 0; i < rgb.size(); i += 3) rgb[i] = fill[0], rgb[i + 1] = fill[1], rgb[i + 2] = fill[2];
}

void Raster::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  uint8_t* p = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
  p[0] = c[0], p[1] = c[1], p[2] = c[2];
}

Rgb Raster::get(int x, int y) const {
  const uint8_t* p = &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
  return {p[0], p[1], p[2]};
}

void Raster::fill_rect(int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(0, y0); y <= std::min(height - 1, y1); ++y)
    for (int x = std::max(0, x0); x <= std::min(width - 1, x1); ++x) set(x, y, c);
}

void Raster::line(int x0, int y0, int x1, int y1, Rgb c, int thickness) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  const int lo = -(thickness - 1) / 2, hi = thickness / 2;
  for (;;) {
    fill_rect(x0 + lo, y0 + lo, x0 + hi, y0 + hi, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, x0 += sx;
    if (e2 <= dx) err += dx, y0 += sy;
  }
}

int Raster::text_width(const std::string& s, int scale) { return static_cast<int>(s.size()) * 6 * scale; }

void Raster::text(int x, int y_top, const std::string& s, Rgb c, int scale) {
  for (char ch : s) {
    if (const Glyph* g = glyph(ch))
      for (int r = 0; r < 7; ++r)
        for (int col = 0; col < 5; ++col)
          if (g->rows[r] & (0x10 >> col)) fill_rect(x + col * scale, y_top + r * scale, x + col * scale + scale - 1,
                                                    y_top + r * scale + scale - 1, c);
    x += 6 * scale;
  }
}

namespace {
void put_u32(std::vector<uint8_t>& out, uint32_t v) {  // PNG integers are big-endian
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}

// One chunk: length, type, data, CRC-32 of type + data.
void put_chunk(std::vector<uint8_t>& out, const char type[4], const uint8_t* data, size_t n) {
  put_u32(out, static_cast<uint32_t>(n));
  const size_t at = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + n);
  put_u32(out, static_cast<uint32_t>(libdeflate_crc32(0, out.data() + at, n + 4)));
}

}  // namespace

// PNG (8-bit RGB, no interlace) written here around one libdeflate zlib stream: each row takes the
// 'sub' filter (the pictures are mostly flat background: rows of zeros), and libdeflate's level 1
// compresses the whole image in one call. (libpng + zlib level 1 with the same filter: 390 M
// instructions for the 10 s walk's two views, ~15% of a whole `wearmap run`; before it, libpng's
// simplified API tried every filter at zlib level 6.)
// The two work buffers are not zero-filled: the filtered rows are all written, and of the
// compressor's bound-sized output only the bytes it writes (1% of the raw rows for the 2.5 s pcap's
// top view, 32% for the 65 s walk's) are ever touched (a
// zero-filled bound faulted in its every page: for the 2.5 s pcap's 1600 x 998 top view the two
// vectors were 23% of the run's page faults).
std::vector<uint8_t> Raster::encode_png() const {
  const size_t row = static_cast<size_t>(width) * 3, n = static_cast<size_t>(height) * (row + 1);
  const std::unique_ptr<uint8_t[]> filtered(new uint8_t[n]);
  for (int r = 0; r < height; ++r) {
    const uint8_t* in = rgb.data() + static_cast<size_t>(r) * row;
    uint8_t* f = filtered.get() + static_cast<size_t>(r) * (row + 1);
    f[0] = 1;  // filter type 1: sub, each byte minus the one of the pixel to its left
    for (size_t i = 0; i < row; ++i) f[1 + i] = static_cast<uint8_t>(in[i] - (i >= 3 ? in[i - 3] : 0));
  }
  const std::unique_ptr<libdeflate_compressor, void (*)(libdeflate_compressor*)> c(libdeflate_alloc_compressor(1),
                                                                                  libdeflate_free_compressor);
  if (!c) throw Error("png", "cannot create the encoder (out of memory)");
  const size_t bound = libdeflate_zlib_compress_bound(c.get(), n);
  const std::unique_ptr<uint8_t[]> z(new uint8_t[bound]);
  const size_t zn = libdeflate_zlib_compress(c.get(), filtered.get(), n, z.get(), bound);
  if (zn == 0) throw Error("png", "encoding failed");  // (the bound was the compressor's own)
  std::vector<uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  out.reserve(out.size() + zn + 64);
  std::vector<uint8_t> ihdr;
  put_u32(ihdr, static_cast<uint32_t>(width));
  put_u32(ihdr, static_cast<uint32_t>(height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // bit depth 8, RGB, deflate, adaptive filtering, no interlace
  put_chunk(out, "IHDR", ihdr.data(), ihdr.size());
  put_chunk(out, "IDAT", z.get(), zn);
  put_chunk(out, "IEND", nullptr, 0);
  return out;
}

}  // namespace wearmap
