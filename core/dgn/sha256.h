// SHA-256 (FIPS 180-4) of bytes, as lowercase hex: the model file checksum.
#ifndef UAVCR_CORE_DGN_SHA256_H_
#define UAVCR_CORE_DGN_SHA256_H_

#include <string>
#include <string_view>

namespace uavcr::dgn {

// 64 lowercase hex digits.
std::string Sha256Hex(std::string_view bytes);

}  // namespace uavcr::dgn

#endif  // UAVCR_CORE_DGN_SHA256_H_
