#pragma once
// LZF (Marc Lehmann's liblzf format), as PCL uses it for DATA binary_compressed. Own
// implementation of the published format: a control byte < 32 starts a run of ctrl+1 literals;
// otherwise the top 3 bits are a length (7 = one more length byte follows), the low 5 bits and the
// next byte a back-reference distance - 1 (up to 8192), the copy length being length + 2.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace wearmap::io {

// Never fails: incompressible input grows by at most 1 byte per 32.
std::vector<uint8_t> lzf_compress(const uint8_t* in, size_t n);

// Decodes exactly out_n bytes. Returns false with *error = "<reason> at compressed byte N" when
// the data is corrupt, references before the start, or does not produce exactly out_n bytes.
bool lzf_decompress(const uint8_t* in, size_t n, uint8_t* out, size_t out_n, std::string* error);

}  // namespace wearmap::io
