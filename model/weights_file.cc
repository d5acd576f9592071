#include "model/weights_file.h"

#include <cstring>
#include <fstream>
#include <system_error>

#include "absl/strings/str_cat.h"

namespace uavcr::model {

namespace {

constexpr uint32_t kMaxNameLength = 256;
// Smallest possible tensor record: name length, 1-byte name, rows, cols, one float.
constexpr uint64_t kMinRecordBytes = 4 + 1 + 4 + 4 + 4;

void PutU32(uint32_t v, std::string* out) {
  const char bytes[4] = {static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff),
                         static_cast<char>((v >> 16) & 0xff), static_cast<char>((v >> 24) & 0xff)};
  out->append(bytes, 4);
}

uint32_t GetU32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return static_cast<uint32_t>(u[0]) | (static_cast<uint32_t>(u[1]) << 8) |
         (static_cast<uint32_t>(u[2]) << 16) | (static_cast<uint32_t>(u[3]) << 24);
}

// Debian's absl has its own string_view type; AlphaNum does not take std::string_view.
absl::string_view Sv(std::string_view s) { return absl::string_view(s.data(), s.size()); }

// A cursor over the file that never reads past its end.
class Reader {
 public:
  Reader(std::string_view bytes, std::string_view source) : bytes_(bytes), source_(source) {}

  uint64_t remaining() const { return bytes_.size() - pos_; }
  uint64_t pos() const { return pos_; }

  absl::Status Need(uint64_t n, std::string_view what) const {
    if (n > remaining()) {
      return absl::DataLossError(absl::StrCat(Sv(source_), ": truncated at byte ", pos_, ": ",
                                              Sv(what), " needs ", n, " bytes, ", remaining(),
                                              " left"));
    }
    return absl::OkStatus();
  }
  absl::StatusOr<uint32_t> U32(std::string_view what) {
    if (absl::Status s = Need(4, what); !s.ok()) return s;
    const uint32_t v = GetU32(bytes_.data() + pos_);
    pos_ += 4;
    return v;
  }
  std::string_view Take(uint64_t n) {  // after Need(n)
    std::string_view s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  std::string_view bytes_;
  std::string_view source_;
  uint64_t pos_ = 0;
};

}  // namespace

absl::StatusOr<std::string> SerializeWeights(const NamedTensors& tensors) {
  std::string out(kWeightsMagic);
  PutU32(static_cast<uint32_t>(tensors.size()), &out);
  for (const auto& [name, m] : tensors) {
    if (name.empty() || name.size() > kMaxNameLength) {
      return absl::InvalidArgumentError(absl::StrCat(
          "weights: tensor name \"", name, "\" must be 1 to ", kMaxNameLength, " bytes long"));
    }
    if (m.rows() < 1 || m.cols() < 1 || m.rows() > UINT32_MAX || m.cols() > UINT32_MAX) {
      return absl::InvalidArgumentError(absl::StrCat("weights: tensor \"", name, "\" is ", m.rows(),
                                                     "x", m.cols(),
                                                     ": both dimensions must be in [1, 2^32)"));
    }
    PutU32(static_cast<uint32_t>(name.size()), &out);
    out.append(name);
    PutU32(static_cast<uint32_t>(m.rows()), &out);
    PutU32(static_cast<uint32_t>(m.cols()), &out);
    out.reserve(out.size() + 4 * static_cast<size_t>(m.size()));
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      uint32_t bits;
      std::memcpy(&bits, m.data() + i, 4);
      PutU32(bits, &out);
    }
  }
  return out;
}

absl::StatusOr<NamedTensors> ParseWeights(std::string_view bytes, std::string_view source) {
  Reader in(bytes, source);
  if (absl::Status s = in.Need(kWeightsMagic.size(), "magic"); !s.ok()) return s;
  if (in.Take(kWeightsMagic.size()) != kWeightsMagic) {
    return absl::DataLossError(absl::StrCat(Sv(source), ": not a weights file (magic is not \"",
                                            Sv(kWeightsMagic), "\")"));
  }
  absl::StatusOr<uint32_t> count = in.U32("tensor count");
  if (!count.ok()) return count.status();
  if (*count > in.remaining() / kMinRecordBytes) {
    return absl::DataLossError(absl::StrCat(Sv(source), ": tensor count ", *count,
                                            " cannot fit in the ", in.remaining(),
                                            " bytes that follow"));
  }
  NamedTensors tensors;
  for (uint32_t t = 0; t < *count; ++t) {
    const std::string where = absl::StrCat(Sv(source), ": tensor ", t);
    absl::StatusOr<uint32_t> name_length = in.U32(absl::StrCat("tensor ", t, " name length"));
    if (!name_length.ok()) return name_length.status();
    if (*name_length == 0 || *name_length > kMaxNameLength) {
      return absl::DataLossError(absl::StrCat(where, ": name length ", *name_length,
                                              " is not in [1, ", kMaxNameLength, "]"));
    }
    if (absl::Status s = in.Need(*name_length, absl::StrCat("tensor ", t, " name")); !s.ok()) {
      return s;
    }
    const std::string name(in.Take(*name_length));
    for (unsigned char c : name) {
      if (c < 0x21 || c > 0x7e) {
        return absl::DataLossError(
            absl::StrCat(where, ": name has a non-printable byte ", static_cast<int>(c)));
      }
    }
    const std::string named = absl::StrCat(where, " \"", name, "\"");
    absl::StatusOr<uint32_t> rows = in.U32(absl::StrCat("tensor \"", name, "\" rows"));
    if (!rows.ok()) return rows.status();
    absl::StatusOr<uint32_t> cols = in.U32(absl::StrCat("tensor \"", name, "\" cols"));
    if (!cols.ok()) return cols.status();
    if (*rows == 0 || *cols == 0) {
      return absl::DataLossError(absl::StrCat(named, ": empty shape ", *rows, "x", *cols));
    }
    // rows, cols < 2^32, so their product fits in 64 bits, but times 4 bytes it may not
    // (2^31 x 2^31 x 4 wraps to 0): bound the element count by what is left first.
    const uint64_t elements = uint64_t{*rows} * uint64_t{*cols};
    if (elements > in.remaining() / 4) {
      return absl::DataLossError(absl::StrCat(named, ": ", *rows, "x", *cols,
                                              " float32 cannot fit in the ", in.remaining(),
                                              " bytes that follow"));
    }
    const uint64_t data_bytes = elements * 4;
    if (absl::Status s = in.Need(data_bytes, absl::StrCat("tensor \"", name, "\" data (", *rows,
                                                          "x", *cols, " float32)"));
        !s.ok()) {
      return s;
    }
    FeatureMatrix m(static_cast<Eigen::Index>(*rows), static_cast<Eigen::Index>(*cols));
    const char* p = in.Take(data_bytes).data();
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      const uint32_t bits = GetU32(p + 4 * i);
      std::memcpy(m.data() + i, &bits, 4);
    }
    if (!tensors.emplace(name, std::move(m)).second) {
      return absl::DataLossError(absl::StrCat(named, ": duplicate name"));
    }
  }
  if (in.remaining() != 0) {
    return absl::DataLossError(absl::StrCat(Sv(source), ": ", in.remaining(),
                                            " unexpected trailing bytes at byte ", in.pos()));
  }
  return tensors;
}

absl::StatusOr<std::string> ReadFileBytes(const std::filesystem::path& path, int64_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    return absl::NotFoundError(absl::StrCat(path.string(), ": no such file"));
  }
  if (!std::filesystem::is_regular_file(status)) {
    return absl::InvalidArgumentError(absl::StrCat(path.string(), ": not a regular file"));
  }
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) {
    return absl::UnavailableError(absl::StrCat(path.string(), ": ", ec.message()));
  }
  if (size > static_cast<uintmax_t>(max_bytes)) {
    return absl::InvalidArgumentError(
        absl::StrCat(path.string(), ": ", size, " bytes exceeds the limit of ", max_bytes));
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) return absl::UnavailableError(absl::StrCat(path.string(), ": cannot open"));
  std::string bytes(size, '\0');
  file.read(bytes.data(), static_cast<std::streamsize>(size));
  if (file.gcount() != static_cast<std::streamsize>(size)) {
    return absl::UnavailableError(
        absl::StrCat(path.string(), ": short read (", file.gcount(), " of ", size, " bytes)"));
  }
  return bytes;
}

absl::Status WriteWeightsFile(const std::filesystem::path& path, const NamedTensors& tensors) {
  absl::StatusOr<std::string> bytes = SerializeWeights(tensors);
  if (!bytes.ok()) return bytes.status();
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) return absl::UnavailableError(absl::StrCat(path.string(), ": cannot create"));
  file.write(bytes->data(), static_cast<std::streamsize>(bytes->size()));
  file.close();
  if (!file) return absl::UnavailableError(absl::StrCat(path.string(), ": write failed"));
  return absl::OkStatus();
}

absl::StatusOr<NamedTensors> ReadWeightsFile(const std::filesystem::path& path) {
  absl::StatusOr<std::string> bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  return ParseWeights(*bytes, path.string());
}

}  // namespace uavcr::model
