// Reading MATLAB v5 .mat files (the reader of cmfm/io/mat_file.hpp), on the file's bytes rather than
// through matio: matio trusts the sizes in a file's headers (a 3 kB file whose array header claims
// 400 000 000 x 1 doubles makes it allocate 3.2 GB, and a short element makes it read past its
// buffer), while here every size is checked against the bytes that are there before anything is
// allocated. Format: "MAT-File Format", The MathWorks, 2023 (the v5 layout: a 128-byte header,
// then data elements, each an 8-byte tag (type, byte count) or a 4-byte small-element tag, padded
// to 8 bytes; a variable is a miMATRIX element of sub-elements: array flags, dimensions, name, and
// the data; MATLAB's v7 compresses each variable into a miCOMPRESSED element, a zlib stream).
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "../input_file.hpp"
#include "cmfm/error.hpp"
#include "cmfm/io/mat_file.hpp"

namespace cmfm {

namespace {

// The file's bytes and its inflated variables are each at most this large: a run at the limit
// reads and holds some hundred MiB, and a compressed element cannot inflate beyond it (zlib's
// ratio reaches 1032:1, so the compressed size alone bounds nothing useful).
constexpr std::size_t kMaxMatBytes = 64u << 20;

// Data types (miINT8 ...) and array classes (mxCELL_CLASS ...) of the v5 format, as numbered there.
enum DataType : std::uint32_t {
  kMiInt8 = 1,
  kMiUint8 = 2,
  kMiInt16 = 3,
  kMiUint16 = 4,
  kMiInt32 = 5,
  kMiUint32 = 6,
  kMiSingle = 7,
  kMiDouble = 9,
  kMiInt64 = 12,
  kMiUint64 = 13,
  kMiMatrix = 14,
  kMiCompressed = 15,
  kMiUtf8 = 16,
  kMiUtf16 = 17,
  kMiUtf32 = 18,
};
enum ArrayClass : std::uint32_t {
  kCellClass = 1,
  kCharClass = 4,
  kFirstNumericClass = 6,
  kLastNumericClass = 15
};
constexpr std::uint32_t kComplexFlag = 0x0800;

// Bytes per value of a numeric or text data type; 0 for the others.
std::size_t value_size(std::uint32_t type) {
  switch (type) {
    case kMiInt8:
    case kMiUint8:
    case kMiUtf8:
      return 1;
    case kMiInt16:
    case kMiUint16:
    case kMiUtf16:
      return 2;
    case kMiInt32:
    case kMiUint32:
    case kMiSingle:
    case kMiUtf32:
      return 4;
    case kMiDouble:
    case kMiInt64:
    case kMiUint64:
      return 8;
    default:
      return 0;
  }
}

// One data element: its type and where its data lies in the buffer.
struct Element {
  std::uint32_t type = 0;
  std::size_t begin = 0, size = 0;  // the data, [begin, begin + size)
  std::size_t next = 0;             // where the next element starts
};

// A read-only view of bytes (the file, or one inflated variable) in the file's byte order.
class Bytes {
 public:
  Bytes(const std::string& path, const std::string& data, std::size_t origin, bool swapped)
      : path_(path), data_(data), origin_(origin), swapped_(swapped) {}

  [[noreturn]] void fail(std::size_t at, const std::string& problem) const {
    const std::string place = origin_
                                  ? " (at byte " + std::to_string(at) +
                                        " of the variable compressed at byte " + std::to_string(origin_) + ")"
                                  : " (at byte " + std::to_string(at) + ")";
    throw InputError(path_, problem + place,
                     "give an intact MATLAB v5 file (MATLAB save -v7 or -v6, Octave save -mat7-binary or "
                     "scipy.io.savemat); if it was copied or written, do it again");
  }

  std::size_t size() const { return data_.size(); }
  const std::string& data() const { return data_; }

  std::uint64_t unsigned_value(std::size_t at, std::size_t bytes) const {
    std::uint64_t value = 0;
    for (std::size_t k = 0; k < bytes; ++k) {
      const std::size_t index = swapped_ ? at + k : at + bytes - 1 - k;  // little-endian unless swapped
      value = (value << 8) | static_cast<unsigned char>(data_[index]);
    }
    return value;
  }
  std::uint32_t word(std::size_t at) const { return static_cast<std::uint32_t>(unsigned_value(at, 4)); }

  // The value `index` of an element of a numeric type, as a double.
  double number(const Element& element, std::size_t index) const {
    const std::size_t bytes = value_size(element.type);
    const std::uint64_t raw = unsigned_value(element.begin + index * bytes, bytes);
    const auto sign_extended = [&](int bits) {
      const std::uint64_t sign = std::uint64_t{1} << (bits - 1);
      return static_cast<double>(static_cast<std::int64_t>((raw ^ sign) - sign));
    };
    switch (element.type) {
      case kMiInt8:
        return sign_extended(8);
      case kMiInt16:
        return sign_extended(16);
      case kMiInt32:
        return sign_extended(32);
      case kMiInt64:
        return sign_extended(64);
      case kMiSingle: {
        const auto bits = static_cast<std::uint32_t>(raw);
        float value = 0;
        std::memcpy(&value, &bits, sizeof value);
        return value;
      }
      case kMiDouble: {
        double value = 0;
        std::memcpy(&value, &raw, sizeof value);
        return value;
      }
      default:
        return static_cast<double>(raw);
    }
  }

  // The element at `at`, which must lie inside [at, end). The next one starts at the next multiple
  // of 8 (v5 pads every element but a compressed one); a last element may lack its padding.
  Element element(std::size_t at, std::size_t end) const {
    if (end - at < 8)
      fail(at, "a data element is cut off: " + std::to_string(end - at) + " bytes left, a tag needs 8");
    Element out;
    const std::uint32_t first = word(at);
    if (first >> 16 != 0) {  // small element: byte count in the upper half, data in the second word
      out.type = first & 0xFFFF;
      out.size = first >> 16;
      out.begin = at + 4;
      out.next = at + 8;
      if (out.size > 4)
        fail(at, "a small data element claims " + std::to_string(out.size) + " bytes, more than its 4");
      return out;
    }
    out.type = first;
    out.size = word(at + 4);
    out.begin = at + 8;
    if (out.size > end - out.begin) {
      fail(at, "a data element claims " + std::to_string(out.size) + " bytes, but only " +
                   std::to_string(end - out.begin) + " are left");
    }
    const std::size_t padded = out.type == kMiCompressed ? out.size : (out.size + 7) / 8 * 8;
    out.next = std::min(out.begin + padded, end);
    return out;
  }

 private:
  const std::string& path_;
  const std::string& data_;
  std::size_t origin_;
  bool swapped_;
};

// The product of the dimensions, or nothing when it exceeds `limit` (no overflow: each factor is
// checked against what is left of the limit).
std::optional<std::uint64_t> element_count(const std::vector<std::uint64_t>& dims, std::uint64_t limit) {
  std::uint64_t count = 1;
  for (const std::uint64_t dim : dims) {
    if (dim == 0)
      return 0;
  }
  for (const std::uint64_t dim : dims) {
    if (dim > limit / count)
      return std::nullopt;
    count *= dim;
  }
  return count;
}

// "400000000 x 1": the dimensions as a message gives them.
std::string dims_text(const std::vector<std::uint64_t>& dims) {
  std::string text;
  for (const std::uint64_t dim : dims)
    text += (text.empty() ? "" : " x ") + std::to_string(dim);
  return text;
}

// A parsed miMATRIX header: class, dimensions, name, and where its class-specific data begins.
struct ArrayHeader {
  std::uint32_t flags = 0;
  std::vector<std::uint64_t> dims;
  std::string name;
  std::size_t data = 0, end = 0;
  std::uint32_t array_class() const { return flags & 0xFF; }
};

ArrayHeader array_header(const Bytes& bytes, const Element& matrix) {
  ArrayHeader out;
  out.end = matrix.begin + matrix.size;
  const Element flags = bytes.element(matrix.begin, out.end);
  if (flags.type != kMiUint32 || flags.size != 8)
    bytes.fail(matrix.begin, "a variable does not start with its array flags (miUINT32, 8 bytes)");
  out.flags = bytes.word(flags.begin);
  const Element dims = bytes.element(flags.next, out.end);
  if (dims.type != kMiInt32 || dims.size % 4 != 0 || dims.size < 8)
    bytes.fail(flags.next, "a variable has no dimensions (miINT32, at least 2)");
  for (std::size_t at = dims.begin; at < dims.begin + dims.size; at += 4) {
    const auto dim = static_cast<std::int32_t>(bytes.word(at));
    if (dim < 0)
      bytes.fail(at, "a variable has the negative dimension " + std::to_string(dim));
    out.dims.push_back(static_cast<std::uint64_t>(dim));
  }
  const Element name = bytes.element(dims.next, out.end);
  if (name.type != kMiInt8 && name.type != kMiUint8)
    bytes.fail(dims.next, "a variable has no name element (miINT8)");
  out.name = bytes.data().substr(name.begin, name.size);
  out.data = name.next;
  return out;
}

// The data element at `at` of a variable with `count` values: its values must be `count` of a
// numeric type, so that what the dimensions claim is what the file holds.
Element numeric_data(const Bytes& bytes, std::size_t at, std::size_t end, std::uint64_t count) {
  const Element data = bytes.element(at, end);
  const std::size_t size = value_size(data.type);
  if (size == 0 || data.type == kMiUtf8 || data.type == kMiUtf16 || data.type == kMiUtf32)
    bytes.fail(at,
               "a numeric variable's data has the type " + std::to_string(data.type) + ", not a number type");
  if (data.size != count * size) {
    bytes.fail(at, "a variable's dimensions claim " + std::to_string(count) + " values, but its data holds " +
                       std::to_string(data.size / size));
  }
  return data;
}

// The text of a char variable, as text_of in the writer's terms: UTF-8 and 8-bit data as bytes,
// 16-bit code units below 128 as ASCII (others become '?'). Nothing when it is not a row of text.
std::optional<std::string> text_of(const Bytes& bytes, const ArrayHeader& header) {
  if (header.array_class() != kCharClass || header.dims.size() != 2)
    return std::nullopt;
  const auto count = element_count(header.dims, bytes.size());
  if (!count)
    bytes.fail(header.data, "a text variable's dimensions claim " + dims_text(header.dims) +
                                " characters, more than the file's " + std::to_string(bytes.size()) +
                                " bytes hold");
  if (*count == 0)
    return std::string();
  if (header.dims[0] != 1)
    return std::nullopt;
  const Element data = bytes.element(header.data, header.end);
  const std::size_t size = value_size(data.type);
  if (data.type == kMiUtf8) {
    // The dimension counts code points, the bytes are more for non-ASCII text: only the upper bound
    // holds (a code point has at most 4 bytes).
    if (data.size < *count || data.size > 4 * *count)
      bytes.fail(header.data, "a text variable's dimensions do not fit its UTF-8 data");
    return bytes.data().substr(data.begin, data.size);
  }
  if (size == 0 || data.size != *count * size)
    bytes.fail(header.data, "a text variable's dimensions do not fit its data");
  std::string text;
  text.reserve(*count);
  for (std::uint64_t i = 0; i < *count; ++i) {
    const std::uint64_t unit = bytes.unsigned_value(data.begin + i * size, size);
    text += unit < 128 || size == 1 ? static_cast<char>(unit) : '?';
  }
  return text;
}

// The MatVariable form of one variable, or nothing for a kind that has none.
std::optional<MatVariable> form_of(const Bytes& bytes, const ArrayHeader& header) {
  const std::uint32_t array_class = header.array_class();
  if (array_class >= kFirstNumericClass && array_class <= kLastNumericClass) {
    // Every value takes at least one byte of the file, so more than its size cannot be there.
    const auto count = element_count(header.dims, bytes.size());
    if (!count)
      bytes.fail(header.data, "a variable's dimensions claim " + dims_text(header.dims) +
                                  " values, more than the file's " + std::to_string(bytes.size()) +
                                  " bytes hold");
    const Element real = numeric_data(bytes, header.data, header.end, *count);
    if (header.flags & kComplexFlag || header.dims.size() != 2)
      return std::nullopt;
    Eigen::MatrixXd values(static_cast<Eigen::Index>(header.dims[0]),
                           static_cast<Eigen::Index>(header.dims[1]));
    // Column-major in the file as in Eigen.
    for (std::uint64_t i = 0; i < *count; ++i)
      values.data()[i] = bytes.number(real, i);
    return MatVariable{header.name, values};
  }
  if (const auto text = text_of(bytes, header))
    return MatVariable{header.name, *text};
  if (array_class == kCellClass && header.dims.size() == 2) {
    // Each cell element is a miMATRIX of at least its 8-byte tag.
    const auto count = element_count(header.dims, (header.end - header.data) / 8);
    if (!count)
      bytes.fail(header.data, "a cell's dimensions claim " + dims_text(header.dims) +
                                  " elements, more than its " + std::to_string(header.end - header.data) +
                                  " bytes hold");
    std::vector<std::string> texts;
    std::size_t at = header.data;
    for (std::uint64_t i = 0; i < *count; ++i) {
      const Element cell = bytes.element(at, header.end);
      if (cell.type != kMiMatrix)
        bytes.fail(at, "a cell element is not a miMATRIX");
      at = cell.next;
      const auto text =
          cell.size == 0 ? std::optional<std::string>() : text_of(bytes, array_header(bytes, cell));
      if (!text)
        return std::nullopt;  // not a cell of strings
      texts.push_back(*text);
    }
    return MatVariable{header.name, texts};
  }
  return std::nullopt;  // structs, objects, sparse matrices, functions
}

// The MatVariable form of one variable; the name of one that has none goes to `skipped`.
std::optional<MatVariable> variable_of(const Bytes& bytes, const Element& matrix,
                                       std::vector<std::string>& skipped) {
  if (matrix.size == 0)
    return std::nullopt;  // an empty miMATRIX: MATLAB's placeholder for an empty cell element
  const ArrayHeader header = array_header(bytes, matrix);
  std::optional<MatVariable> variable = form_of(bytes, header);
  if (!variable && !header.name.empty())
    skipped.push_back(header.name);
  return variable;
}

// The zlib stream of a miCOMPRESSED element, inflated to at most `limit` bytes.
std::string inflated(const Bytes& bytes, const Element& compressed, std::size_t limit) {
  z_stream stream{};
  if (inflateInit(&stream) != Z_OK)
    throw InputError("zlib", "cannot start decompressing", "this is a zlib installation problem");
  std::string out;
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data().data() + compressed.begin));
  stream.avail_in = static_cast<uInt>(compressed.size);
  int status = Z_OK;
  while (status == Z_OK) {
    if (out.size() >= limit) {
      inflateEnd(&stream);
      bytes.fail(compressed.begin, "a compressed variable inflates to more than " + std::to_string(limit) +
                                       " bytes, the limit of a .mat file's contents");
    }
    const std::size_t chunk = std::min<std::size_t>(limit - out.size(), 1u << 20);
    const std::size_t before = out.size();
    out.resize(before + chunk);
    stream.next_out = reinterpret_cast<Bytef*>(&out[before]);
    stream.avail_out = static_cast<uInt>(chunk);
    status = inflate(&stream, Z_NO_FLUSH);
    out.resize(before + chunk - stream.avail_out);
  }
  inflateEnd(&stream);
  if (status != Z_STREAM_END)
    bytes.fail(compressed.begin, "a compressed variable is not an intact zlib stream");
  return out;
}

}  // namespace

std::vector<MatVariable> read_mat_file(const std::string& path, std::vector<std::string>* skipped) {
  std::vector<std::string> skipped_names;
  const std::string data = detail::read_input_file(path, kMaxMatBytes, "the .mat file");
  if (data.size() < 128)
    throw InputError(
        path, "is " + std::to_string(data.size()) + " bytes, too short for a .mat file's 128-byte header",
        "give a MATLAB v5 .mat file");
  // Bytes 126-127: "IM" from a little-endian writer, "MI" from a big-endian one; 124-125: 0x0100.
  const bool swapped = data.compare(126, 2, "MI") == 0;
  if (!swapped && data.compare(126, 2, "IM") != 0) {
    throw InputError(path, "is not a MATLAB v5 .mat file (no 'MI' endian mark at byte 126; a v4 file?)",
                     "save it as v5 or v7 (MATLAB save -v7, Octave save -mat7-binary, scipy.io.savemat)");
  }
  const Bytes file(path, data, 0, swapped);
  const std::uint64_t version = file.unsigned_value(124, 2);
  if (version != 0x0100) {
    throw InputError(path,
                     version == 0x0200
                         ? "is a MATLAB v7.3 (HDF5) .mat file, which cmfm does not read"
                         : "has the .mat version " + std::to_string(version) + ", not 5 (0x0100)",
                     "save it as v7 (MATLAB save -v7, Octave save -mat7-binary, scipy.io.savemat)");
  }
  std::vector<MatVariable> variables;
  std::size_t inflated_total = 0;
  for (std::size_t at = 128; at < data.size();) {
    const Element element = file.element(at, data.size());
    std::optional<MatVariable> variable;
    if (element.type == kMiMatrix) {
      variable = variable_of(file, element, skipped_names);
    } else if (element.type == kMiCompressed) {
      const std::string contents = inflated(file, element, kMaxMatBytes - inflated_total);
      inflated_total += contents.size();
      const Bytes inner(path, contents, element.begin, swapped);
      const Element matrix = inner.element(0, contents.size());
      if (matrix.type != kMiMatrix)
        inner.fail(0, "a compressed element does not hold a variable (miMATRIX)");
      variable = variable_of(inner, matrix, skipped_names);
    } else {
      file.fail(at, "a top-level element has the type " + std::to_string(element.type) +
                        ", not a variable (miMATRIX or miCOMPRESSED)");
    }
    if (variable && !variable->name.empty())
      variables.push_back(std::move(*variable));
    at = element.next;
  }
  if (skipped)
    *skipped = std::move(skipped_names);
  return variables;
}

}  // namespace cmfm
