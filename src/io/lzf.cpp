#include "lzf.hpp"

#include <algorithm>
#include <cstring>

namespace wearmap::io {
namespace {
constexpr int kHashLog = 14;
constexpr size_t kMaxLiteral = 32;   // control byte 0..31
constexpr size_t kMaxDistance = 8192;  // 13-bit distance - 1
constexpr size_t kMaxMatch = 264;    // 7 + 255 + 2

inline uint32_t hash3(const uint8_t* p) {
  const uint32_t v = (uint32_t{p[0]} << 16) | (uint32_t{p[1]} << 8) | p[2];
  return (v * 2654435761u) >> (32 - kHashLog);
}
}  // namespace

std::vector<uint8_t> lzf_compress(const uint8_t* in, size_t n) {
  std::vector<uint8_t> out;
  out.reserve(n + n / kMaxLiteral + 16);
  std::vector<int64_t> table(size_t{1} << kHashLog, -1);
  size_t lit_start = 0, ip = 0;
  auto flush_literals = [&](size_t end) {
    while (lit_start < end) {
      const size_t k = std::min(kMaxLiteral, end - lit_start);
      out.push_back(static_cast<uint8_t>(k - 1));
      out.insert(out.end(), in + lit_start, in + lit_start + k);
      lit_start += k;
    }
  };
  while (ip + 2 < n) {
    const uint32_t h = hash3(in + ip);
    const int64_t ref = table[h];
    table[h] = static_cast<int64_t>(ip);
    if (ref >= 0 && ip - static_cast<size_t>(ref) <= kMaxDistance && std::memcmp(in + ref, in + ip, 3) == 0) {
      const size_t r = static_cast<size_t>(ref);
      const size_t max_len = std::min(n - ip, kMaxMatch);
      size_t len = 3;
      while (len < max_len && in[r + len] == in[ip + len]) ++len;
      flush_literals(ip);
      const size_t off = ip - r - 1, code = len - 2;
      if (code < 7) {
        out.push_back(static_cast<uint8_t>((code << 5) | (off >> 8)));
      } else {
        out.push_back(static_cast<uint8_t>((7 << 5) | (off >> 8)));
        out.push_back(static_cast<uint8_t>(code - 7));
      }
      out.push_back(static_cast<uint8_t>(off & 0xff));
      for (size_t k = ip + 1; k < ip + len && k + 2 < n; ++k) table[hash3(in + k)] = static_cast<int64_t>(k);
      ip += len;
      lit_start = ip;
    } else {
      ++ip;
    }
  }
  flush_literals(n);
  return out;
}

bool lzf_decompress(const uint8_t* in, size_t n, uint8_t* out, size_t out_n, std::string* error) {
  size_t ip = 0, op = 0;
  auto fail = [&](const char* what, size_t at) {
    if (error) *error = std::string(what) + " at compressed byte " + std::to_string(at);
    return false;
  };
  while (ip < n) {
    const size_t ctrl_at = ip;
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (ip + len > n) return fail("LZF literal run past the end of the data", ctrl_at);
      if (op + len > out_n) return fail("LZF data decodes to more bytes than declared", ctrl_at);
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {
      size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= n) return fail("LZF back-reference cut short", ctrl_at);
        len += in[ip++];
      }
      if (ip >= n) return fail("LZF back-reference cut short", ctrl_at);
      const size_t dist = ((size_t{ctrl} & 0x1f) << 8) + in[ip++] + 1;
      len += 2;
      if (dist > op) return fail("LZF back-reference before the start of the output", ctrl_at);
      if (op + len > out_n) return fail("LZF data decodes to more bytes than declared", ctrl_at);
      const uint8_t* ref = out + op - dist;
      for (size_t k = 0; k < len; ++k) out[op + k] = ref[k];  // overlapping copies repeat bytes
      op += len;
    }
  }
  if (op != out_n) return fail("LZF data decodes to fewer bytes than declared", n);
  return true;
}

}  // namespace wearmap::io
