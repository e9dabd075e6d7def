#include "cmfm/io/mat_file.hpp"

#include "atomic_write.hpp"

#include <matio.h>

#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <system_error>

#include "cmfm/error.hpp"

namespace cmfm {

namespace {

// A fixed header text instead of matio's default, which holds the time of writing: the same
// variables then give the same bytes, so that exports can be compared and diffed.
const char kHeader[] = "MATLAB 5.0 MAT-file, Created by: cmfm (libmatio)";

struct VariableDeleter {
  void operator()(matvar_t* variable) const { Mat_VarFree(variable); }
};
using VariablePtr = std::unique_ptr<matvar_t, VariableDeleter>;

// Only for the paths that leave by an exception; the normal path closes the file itself to check
// what Mat_Close returns.
struct FileCloser {
  void operator()(mat_t* file) const { Mat_Close(file); }
};
using FilePtr = std::unique_ptr<mat_t, FileCloser>;

// MATLAB's rule for variable names (isvarname), with namelengthmax = 63.
bool valid_name(const std::string& name) {
  const auto letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
  if (name.empty() || name.size() > 63 || !letter(name[0]))
    return false;
  for (char c : name) {
    if (!letter(c) && !(c >= '0' && c <= '9') && c != '_')
      return false;
  }
  return true;
}

// Text as matio 1.5 wants it for a MAT_T_UTF8 char array: the dimension is the number of code
// points, and matio walks that many UTF-8 sequences through the data to find the byte count. So
// the text must be well-formed UTF-8 (a stray byte would make it read past the end): every byte
// that does not start a valid sequence becomes U+FFFD, as a decoder would show it.
struct Utf8Text {
  std::string bytes;
  std::size_t code_points = 0;
};

Utf8Text well_formed_utf8(const std::string& text) {
  Utf8Text out;
  out.bytes.reserve(text.size());
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  for (std::size_t i = 0; i < text.size(); ++out.code_points) {
    const unsigned lead = byte(i);
    const std::size_t length = lead < 0x80                    ? 1
                               : lead >= 0xC2 && lead <= 0xDF ? 2
                               : lead >= 0xE0 && lead <= 0xEF ? 3
                               : lead >= 0xF0 && lead <= 0xF4 ? 4
                                                              : 0;
    bool ok = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; ok && k < length; ++k)
      ok = (byte(i + k) & 0xC0) == 0x80;
    // No overlong forms, no UTF-16 surrogates, nothing above U+10FFFF (RFC 3629).
    if (ok && length >= 3) {
      const unsigned second = byte(i + 1);
      ok = !(lead == 0xE0 && second < 0xA0) && !(lead == 0xED && second > 0x9F) &&
           !(lead == 0xF0 && second < 0x90) && !(lead == 0xF4 && second > 0x8F);
    }
    if (ok) {
      out.bytes.append(text, i, length);
      i += length;
    } else {
      out.bytes += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

// The variables below point into the caller's data (MAT_F_DONT_COPY_DATA) instead of copying it;
// Mat_VarFree then leaves that data alone. The data must outlive Mat_VarWrite.

VariablePtr matrix_variable(const char* name, const Eigen::MatrixXd& matrix) {
  // Eigen's default storage is column-major, the order of MATLAB, so the data is written as it is.
  std::size_t dims[2] = {static_cast<std::size_t>(matrix.rows()), static_cast<std::size_t>(matrix.cols())};
  return VariablePtr(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                                   const_cast<double*>(matrix.data()), MAT_F_DONT_COPY_DATA));
}

// A 1 x n char array, as miUTF8 (a text type of the v5 format) rather than MATLAB's own 16-bit
// chars (MAT_T_UINT16): scipy.io.loadmat decodes 16-bit chars with the system codec by default and
// fails on them. MAT_T_UINT8 would get the same tag but the byte count as dimension, which scipy
// rejects for non-ASCII text.
VariablePtr char_variable(const char* name, const Utf8Text& text) {
  // Not copied: matio would copy only `code_points` bytes, fewer than the text has when it is not
  // ASCII, and then walk past the copy when writing.
  std::size_t dims[2] = {1, text.code_points};
  return VariablePtr(Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UTF8, 2, dims,
                                   const_cast<char*>(text.bytes.data()), MAT_F_DONT_COPY_DATA));
}

// An n x 1 cell array of 1 x m char arrays. The cell owns its elements (Mat_VarFree frees them) but
// not their text.
VariablePtr cell_variable(const char* name, const std::vector<Utf8Text>& texts) {
  if (texts.size() > static_cast<std::size_t>(INT_MAX))
    return nullptr;
  std::size_t dims[2] = {texts.size(), 1};
  VariablePtr cell(Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0));
  if (!cell)
    return nullptr;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    VariablePtr element = char_variable(nullptr, texts[i]);
    if (!element)
      return nullptr;
    // Mat_VarSetCell returns the previous element (none here) and also null on failure, so
    // success is checked by reading the element back.
    const int index = static_cast<int>(i);
    Mat_VarSetCell(cell.get(), index, element.get());
    if (Mat_VarGetCell(cell.get(), index) != element.get())
      return nullptr;
    element.release();
  }
  return cell;
}

bool write_variable(mat_t* file, const MatVariable& variable) {
  const char* name = variable.name.c_str();
  VariablePtr matvar;
  std::vector<Utf8Text> texts;  // complete before any variable points into it
  if (const auto* matrix = std::get_if<Eigen::MatrixXd>(&variable.value)) {
    matvar = matrix_variable(name, *matrix);
  } else if (const auto* text = std::get_if<std::string>(&variable.value)) {
    texts.push_back(well_formed_utf8(*text));
    matvar = char_variable(name, texts.front());
  } else {
    for (const std::string& string : std::get<std::vector<std::string>>(variable.value))
      texts.push_back(well_formed_utf8(string));
    matvar = cell_variable(name, texts);
  }
  return matvar && Mat_VarWrite(file, matvar.get(), MAT_COMPRESSION_NONE) == 0;
}

bool write_variables(const std::string& path, const std::vector<MatVariable>& variables) {
  FilePtr file(Mat_CreateVer(path.c_str(), kHeader, MAT_FT_MAT5));
  if (!file)
    return false;
  bool ok = true;
  for (std::size_t i = 0; ok && i < variables.size(); ++i)
    ok = write_variable(file.get(), variables[i]);
  return Mat_Close(file.release()) == 0 && ok;
}

// Whether the data elements from `begin` tile [begin, end) of the file exactly, each miMATRIX
// element's own content included; `count` is the number of elements at this level. With `top`,
// every element must be a miMATRIX (a variable).
bool elements_tile(std::ifstream& in, std::uint64_t begin, std::uint64_t end, bool top, std::size_t& count) {
  constexpr std::uint32_t kMiMatrix = 14;
  std::uint64_t at = begin;
  for (; at < end; ++count) {
    if (end - at < 8)
      return false;
    // matio writes in the machine's byte order (the header says which), so the tag is read in it.
    char tag[8];
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(tag, sizeof tag))
      return false;
    std::uint32_t first = 0, second = 0;
    std::memcpy(&first, tag, 4);
    std::memcpy(&second, tag + 4, 4);
    if (first >> 16 != 0) {  // a small data element: size and type in the first word, data in the second
      if (top)
        return false;
      at += 8;
      continue;
    }
    const std::uint64_t content = at + 8;
    const std::uint64_t next = content + (static_cast<std::uint64_t>(second) + 7) / 8 * 8;
    if (next > end)
      return false;
    if (first == kMiMatrix) {
      std::size_t inner = 0;
      if (!elements_tile(in, content, content + second, false, inner))
        return false;
    } else if (top) {
      return false;
    }
    at = next;
  }
  return at == end;
}

// matio 1.5 does not check its fwrite and fclose calls: on a full disk (or past a file size limit)
// it reports success and leaves a truncated file, whose last variable may even get a tag that fits
// the truncated length (matio sizes it from the file position). So the file is checked here: an
// uncompressed v5 file is a 128-byte header and then one miMATRIX element per variable, made of
// data elements whose tags give their sizes; a short write breaks that tiling.
bool complete_mat_file(const std::string& path, std::size_t variables) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in)
    return false;
  const std::streamoff size = in.tellg();
  std::size_t count = 0;
  return size >= 128 && elements_tile(in, 128, static_cast<std::uint64_t>(size), true, count) &&
         count == variables;
}

}  // namespace

void write_mat_file(const std::string& path, const std::vector<MatVariable>& variables) {
  // Names are checked before anything is written, so that a bad one leaves an old file alone.
  std::set<std::string> names;
  for (const MatVariable& variable : variables) {
    const std::string where = "variable '" + variable.name + "' of file '" + path + "'";
    if (!valid_name(variable.name)) {
      throw InputError(where, "is not a valid MATLAB variable name",
                       "start it with a letter and use only letters, digits and '_', at most 63 characters");
    }
    if (!names.insert(variable.name).second)
      throw InputError(where, "is given twice", "give every variable its own name");
  }
  // matio writes only to a file of its own opening: it is given the name of the temporary that
  // write_atomically created exclusively, and commit_temporary_file checks that name still holds it.
  detail::write_atomically(path, [&](const std::string& temporary, std::FILE*) {
    return write_variables(temporary, variables) && complete_mat_file(temporary, variables.size());
  });
}

}  // namespace cmfm
