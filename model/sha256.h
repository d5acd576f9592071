// SHA-256 (FIPS 180-4) of bytes, as lowercase hex: the model file checksum.
#ifndef UAVCR_MODEL_SHA256_H_
#define UAVCR_MODEL_SHA256_H_

#include <string>
#include <string_view>

namespace uavcr::model {

// 64 lowercase hex digits.
std::string Sha256Hex(std::string_view bytes);

}  // namespace uavcr::model

#endif  // UAVCR_MODEL_SHA256_H_
