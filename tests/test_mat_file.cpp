// MATLAB v5 .mat export (mat_file.hpp): every kind of variable read back bitwise through matio's
// own reader and through scipy.io.loadmat, and the failures (bad or duplicate names, a missing
// directory, a full disk) that must leave no partial file and an old file intact.
#include <gtest/gtest.h>
#include <matio.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "cmfm/cmfm.hpp"
#include "test_support.hpp"

namespace cmfm::test {
namespace {

namespace fs = std::filesystem;

// A fresh directory under the system's temporary directory, removed at the end of the test.
class MatFile : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    directory_ = fs::temp_directory_path() / ("cmfm_mat_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(directory_);
    fs::create_directories(directory_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(directory_, ignored);
  }
  std::vector<std::string> partial_files() const { return test::partial_files(directory_); }
  std::string path(const std::string& name) const { return (directory_ / name).string(); }
  fs::path directory_;
};

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Distinctive doubles: the smallest normal power of ten, a negative zero, 1/3 (needs all 17
// digits), the smallest subnormal, a huge negative value and the double after 1.
Eigen::MatrixXd distinctive_matrix() {
  Eigen::MatrixXd a(3, 2);
  a << 1e-300, std::numeric_limits<double>::denorm_min(),  //
      -0.0, -2.5e300,                                      //
      1.0 / 3.0, std::nextafter(1.0, 2.0);
  return a;
}

std::vector<MatVariable> sample_variables() {
  return {{"A", distinctive_matrix()},
          {"dt", Eigen::MatrixXd::Constant(1, 1, 1e-4).eval()},
          {"empty", Eigen::MatrixXd(0, 3)},
          {"title", std::string("two-dof model,  flow 1 kg/s")},
          {"labels", std::vector<std::string>{"n1.ux", "tube 2", "x"}},
          {"blank", std::string()},
          {"no_labels", std::vector<std::string>{}}};
}

// matio's reading side, closed and freed by the destructors.
struct VariableDeleter {
  void operator()(matvar_t* variable) const { Mat_VarFree(variable); }
};
using VariablePtr = std::unique_ptr<matvar_t, VariableDeleter>;

class MatReader {
 public:
  explicit MatReader(const std::string& path) : file_(Mat_Open(path.c_str(), MAT_ACC_RDONLY)) {}
  ~MatReader() {
    if (file_)
      Mat_Close(file_);
  }
  MatReader(const MatReader&) = delete;
  MatReader& operator=(const MatReader&) = delete;
  bool is_open() const { return file_ != nullptr; }
  mat_ft version() const { return Mat_GetVersion(file_); }
  VariablePtr read(const std::string& name) const { return VariablePtr(Mat_VarRead(file_, name.c_str())); }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    Mat_Rewind(file_);
    while (matvar_t* info = Mat_VarReadNextInfo(file_)) {
      out.push_back(info->name);
      Mat_VarFree(info);
    }
    return out;
  }

 private:
  mat_t* file_;
};

void expect_matrix(const MatReader& reader, const std::string& name, const Eigen::MatrixXd& expected) {
  SCOPED_TRACE(name);
  const VariablePtr variable = reader.read(name);
  ASSERT_TRUE(variable);
  EXPECT_EQ(variable->class_type, MAT_C_DOUBLE);
  EXPECT_EQ(variable->data_type, MAT_T_DOUBLE);
  EXPECT_FALSE(variable->isComplex);
  ASSERT_EQ(variable->rank, 2);
  EXPECT_EQ(variable->dims[0], static_cast<std::size_t>(expected.rows()));
  EXPECT_EQ(variable->dims[1], static_cast<std::size_t>(expected.cols()));
  const std::size_t bytes = expected.size() * sizeof(double);
  ASSERT_EQ(variable->nbytes, bytes);
  // Bitwise, so that -0.0 and every last digit count; MATLAB's order is column-major as Eigen's.
  if (bytes > 0) {
    EXPECT_EQ(std::memcmp(variable->data, expected.data(), bytes), 0);
  }
}

// A 1 x n char array whose UTF-8 bytes are `expected`, with n = `characters` code points.
void expect_chars(const matvar_t* variable, const std::string& expected, std::size_t characters) {
  ASSERT_TRUE(variable);
  EXPECT_EQ(variable->class_type, MAT_C_CHAR);
  EXPECT_EQ(variable->data_type, MAT_T_UTF8);
  ASSERT_EQ(variable->rank, 2);
  EXPECT_EQ(variable->dims[0], 1u);
  EXPECT_EQ(variable->dims[1], characters);
  ASSERT_EQ(variable->nbytes, expected.size());
  if (!expected.empty()) {
    EXPECT_EQ(std::string(static_cast<const char*>(variable->data), variable->nbytes), expected);
  }
}

void expect_cell(const MatReader& reader, const std::string& name, const std::vector<std::string>& expected) {
  SCOPED_TRACE(name);
  const VariablePtr variable = reader.read(name);
  ASSERT_TRUE(variable);
  EXPECT_EQ(variable->class_type, MAT_C_CELL);
  ASSERT_EQ(variable->rank, 2);
  EXPECT_EQ(variable->dims[0], expected.size());  // a column, as {'a'; 'b'}
  EXPECT_EQ(variable->dims[1], 1u);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(i);
    expect_chars(Mat_VarGetCell(variable.get(), static_cast<int>(i)), expected[i], expected[i].size());
  }
}

TEST_F(MatFile, EveryKindOfVariableReadsBackBitwiseThroughMatio) {
  const std::vector<MatVariable> variables = sample_variables();
  write_mat_file(path("model.mat"), variables);
  EXPECT_TRUE(partial_files().empty());

  const std::string bytes = bytes_of(path("model.mat"));
  ASSERT_GE(bytes.size(), 128u);
  EXPECT_EQ(bytes.compare(0, 19, "MATLAB 5.0 MAT-file"), 0);
  EXPECT_EQ(bytes.substr(126, 2), "IM");  // little-endian v5 file

  const MatReader reader(path("model.mat"));
  ASSERT_TRUE(reader.is_open());
  EXPECT_EQ(reader.version(), MAT_FT_MAT5);
  EXPECT_EQ(reader.names(),
            (std::vector<std::string>{"A", "dt", "empty", "title", "labels", "blank", "no_labels"}));
  expect_matrix(reader, "A", distinctive_matrix());
  expect_matrix(reader, "dt", Eigen::MatrixXd::Constant(1, 1, 1e-4));
  expect_matrix(reader, "empty", Eigen::MatrixXd(0, 3));
  const std::string title = "two-dof model,  flow 1 kg/s";
  expect_chars(reader.read("title").get(), title, title.size());
  expect_chars(reader.read("blank").get(), "", 0);
  expect_cell(reader, "labels", {"n1.ux", "tube 2", "x"});
  expect_cell(reader, "no_labels", {});
}

TEST_F(MatFile, TextIsUtf8WithOneCharacterPerCodePointAndMalformedBytesReplaced) {
  // Greek, Latin-1, a character outside the BMP, then a stray continuation byte, an overlong '/'
  // and a truncated sequence, each malformed byte becoming U+FFFD.
  const std::string text = "\xCE\xA9 \xC3\xA9 \xF0\x9F\x98\x80|\x80|\xC0\xAF|\xE2\x82";
  const std::string fffd = "\xEF\xBF\xBD";
  const std::string expected =
      "\xCE\xA9 \xC3\xA9 \xF0\x9F\x98\x80|" + fffd + "|" + fffd + fffd + "|" + fffd + fffd;
  write_mat_file(path("text.mat"), {{"s", text}, {"c", std::vector<std::string>{text}}});
  const MatReader reader(path("text.mat"));
  ASSERT_TRUE(reader.is_open());
  expect_chars(reader.read("s").get(), expected, 13);
  const VariablePtr cell = reader.read("c");
  ASSERT_TRUE(cell);
  expect_chars(Mat_VarGetCell(cell.get(), 0), expected, 13);
}

TEST_F(MatFile, SameVariablesGiveTheSameBytesAndNoVariablesAHeaderOnly) {
  write_mat_file(path("a.mat"), sample_variables());
  write_mat_file(path("b.mat"), sample_variables());
  EXPECT_TRUE(bytes_of(path("a.mat")) == bytes_of(path("b.mat")));  // no time stamp in the header

  write_mat_file(path("none.mat"), {});
  EXPECT_EQ(fs::file_size(path("none.mat")), 128u);
  const MatReader reader(path("none.mat"));
  ASSERT_TRUE(reader.is_open());
  EXPECT_TRUE(reader.names().empty());
}

// scipy.io.loadmat's view of the file, which Python users of the export rely on; run by the
// tests' Python (CMFM_PYTHON, the project's .venv/ that scripts/setup.sh makes).
TEST_F(MatFile, ScipyLoadmatReadsEveryKind) {
  write_mat_file(path("model.mat"), sample_variables());
  write_mat_file(path("text.mat"), {{"s", std::string("\xCE\xA9 \xF0\x9F\x98\x80|\x80")}});
  const Eigen::MatrixXd a = distinctive_matrix();
  std::string hex_values;  // column-major, exactly: C's %a is Python's float.fromhex
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "'%a', ", a.data()[k]);
    hex_values += buffer;
  }
  const std::string script = R"(import sys
import numpy as np
import scipy.io
d = scipy.io.loadmat(sys.argv[1])
A = d["A"]
assert A.dtype == np.float64 and A.shape == (3, 2), (A.dtype, A.shape)
expected = np.array([float.fromhex(x) for x in [)" +
                             hex_values + R"(]]).reshape((3, 2), order="F")
assert A.view(np.uint64).tolist() == expected.view(np.uint64).tolist(), A
assert d["dt"].shape == (1, 1) and d["dt"][0, 0] == 1e-4, d["dt"]
assert d["empty"].dtype == np.float64 and d["empty"].shape == (0, 3), d["empty"].shape
# A string is a 1-element array of numpy unicode, a cell an (n, 1) object array of those.
t = d["title"]
assert t.dtype.kind == "U" and t.shape == (1,) and t[0] == "two-dof model,  flow 1 kg/s", repr(t)
c = d["labels"]
assert c.dtype == object and c.shape == (3, 1), (c.dtype, c.shape)
for i, s in enumerate(["n1.ux", "tube 2", "x"]):
    assert c[i, 0].dtype.kind == "U" and c[i, 0].shape == (1,) and c[i, 0][0] == s, repr(c[i, 0])
assert d["blank"].dtype.kind == "U" and d["blank"].size == 0, repr(d["blank"])
assert d["no_labels"].dtype == object and d["no_labels"].shape == (0, 1), repr(d["no_labels"])
# simplify_cells=True: a str and a 1-D object array of str.
s = scipy.io.loadmat(sys.argv[1], simplify_cells=True)
assert s["title"] == "two-dof model,  flow 1 kg/s", repr(s["title"])
assert s["labels"].tolist() == ["n1.ux", "tube 2", "x"], repr(s["labels"])
assert scipy.io.loadmat(sys.argv[2])["s"][0] == "\u03a9 \U0001F600|\ufffd"
)";
  std::ofstream(path("check.py")) << script;
  const std::string command =
      "'" CMFM_PYTHON "' '" + path("check.py") + "' '" + path("model.mat") + "' '" + path("text.mat") + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0) << "scipy.io.loadmat disagrees, see the traceback above";
}

// ---- rejections -----------------------------------------------------------------------------

// `write` must throw Expected (InputError for bad input, IoError for a failed write) whose message
// holds every one of `parts`.
template <class Expected = InputError>
void expect_error(const std::function<void()>& write, const std::vector<std::string>& parts) {
  try {
    write();
    ADD_FAILURE() << "no exception";
  } catch (const Expected& error) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(error.what()).find(part), std::string::npos)
          << error.what() << "\nlacks: " << part;
  } catch (const Error& error) {
    ADD_FAILURE() << "another kind of cmfm::Error: " << error.what();
  }
}

void expect_input_error(const std::function<void()>& write, const std::vector<std::string>& parts) {
  expect_error<InputError>(write, parts);
}

TEST_F(MatFile, InvalidNamesAreRejectedBeforeAnythingIsWritten) {
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  for (const std::string& name :
       std::vector<std::string>{"1abc", "a-b", "", "_a", "a b", "\xC3\xA9t\xC3\xA9", std::string(64, 'a')}) {
    SCOPED_TRACE(name);
    expect_input_error(
        [&] {
          write_mat_file(path("bad.mat"), {{"ok", one}, {name, one}});
        },
        {"variable '" + name + "'", path("bad.mat"), "not a valid MATLAB variable name"});
    EXPECT_FALSE(fs::exists(path("bad.mat")));
    EXPECT_TRUE(partial_files().empty());
  }
  // The limits themselves are accepted: 63 characters, and every allowed kind of character.
  write_mat_file(path("good.mat"), {{std::string(63, 'a'), one}, {"Zz_09", one}});
  const MatReader reader(path("good.mat"));
  EXPECT_EQ(reader.names(), (std::vector<std::string>{std::string(63, 'a'), "Zz_09"}));
}

TEST_F(MatFile, DuplicateNameIsRejected) {
  expect_input_error(
      [&] {
        write_mat_file(
            path("dup.mat"),
            {{"K", Eigen::MatrixXd::Ones(2, 2)}, {"x", std::string("a")}, {"K", std::string("again")}});
      },
      {"variable 'K'", "given twice"});
  EXPECT_FALSE(fs::exists(path("dup.mat")));
  EXPECT_TRUE(partial_files().empty());
}

TEST_F(MatFile, MissingDirectoryOrDirectoryInTheWayLeavesNothing) {
  const std::string missing = path("missing/model.mat");
  expect_input_error([&] { write_mat_file(missing, sample_variables()); },
                     {"file '" + missing + "'", "could not be written", "directory exists"});
  EXPECT_FALSE(fs::exists(path("missing")));

  // The rename fails when a directory has the file's name; the temporary must go too.
  fs::create_directory(path("taken.mat"));
  expect_input_error([&] { write_mat_file(path("taken.mat"), sample_variables()); },
                     {"file '" + path("taken.mat") + "'", "could not be written"});
  EXPECT_TRUE(fs::is_directory(path("taken.mat")));
  EXPECT_TRUE(partial_files().empty());
}

TEST_F(MatFile, OldFileIsLeftIntactByAFailedWrite) {
  write_mat_file(path("model.mat"), sample_variables());
  const std::string before = bytes_of(path("model.mat"));
  EXPECT_THROW(write_mat_file(path("model.mat"),
                              {{"fine", Eigen::MatrixXd::Zero(2, 2)}, {"not-fine", std::string("x")}}),
               InputError);
  EXPECT_THROW(write_mat_file(path("model.mat"), {{"x", std::string("a")}, {"x", std::string("b")}}),
               InputError);
  EXPECT_TRUE(bytes_of(path("model.mat")) == before);  // not EXPECT_EQ: no dump of the bytes
  EXPECT_TRUE(partial_files().empty());
}

// A process file-size limit stands in for a full disk: the writes past it fail (EFBIG), which
// matio itself does not report.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    previous_handler_ = ::signal(SIGXFSZ, SIG_IGN);  // or the first write past the limit kills us
    ::getrlimit(RLIMIT_FSIZE, &previous_);
    rlimit limit = previous_;
    limit.rlim_cur = bytes;
    ok_ = ::setrlimit(RLIMIT_FSIZE, &limit) == 0;
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &previous_);
    ::signal(SIGXFSZ, previous_handler_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  bool ok() const { return ok_; }

 private:
  rlimit previous_{};
  void (*previous_handler_)(int) = SIG_DFL;
  bool ok_ = false;
};

TEST_F(MatFile, FullDiskGivesIoErrorNoPartialFileAndTheOldFileIntact) {
  write_mat_file(path("model.mat"), sample_variables());
  const std::string before = bytes_of(path("model.mat"));
  const Eigen::MatrixXd big = Eigen::MatrixXd::Constant(100000, 1, 0.5);  // 800 kB
  {
    const FileSizeLimit limit(64 * 1024);
    ASSERT_TRUE(limit.ok());
    expect_error<IoError>(
        [&] {
          write_mat_file(path("model.mat"), {{"V", big}});
        },
        {"file '" + path("model.mat") + "'", "could not be written", "disk is not full"});
  }
  // A limit on a variable's boundary: the header and the first variable fit, the second is
  // missing entirely.
  write_mat_file(path("small.mat"), {{"small", Eigen::MatrixXd::Ones(2, 2)}});
  {
    const FileSizeLimit limit(fs::file_size(path("small.mat")));
    ASSERT_TRUE(limit.ok());
    expect_error<IoError>(
        [&] {
          write_mat_file(path("model.mat"), {{"small", Eigen::MatrixXd::Ones(2, 2)}, {"V", big}});
        },
        {"could not be written"});
  }
  EXPECT_TRUE(bytes_of(path("model.mat")) == before);  // not EXPECT_EQ: no dump of the bytes
  EXPECT_TRUE(partial_files().empty());
  write_mat_file(path("model.mat"), {{"V", big}});  // and it works without the limit
  const MatReader reader(path("model.mat"));
  expect_matrix(reader, "V", big);
}

TEST_F(MatFile, ReadMatFileGivesBackWhatWasWritten) {
  // The writer is checked against matio's own reader and SciPy above; this checks the reader.
  const std::vector<MatVariable> variables = sample_variables();
  write_mat_file(path("model.mat"), variables);
  const std::vector<MatVariable> read = read_mat_file(path("model.mat"));
  ASSERT_EQ(read.size(), variables.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    SCOPED_TRACE(variables[i].name);
    EXPECT_EQ(read[i].name, variables[i].name);
    ASSERT_EQ(read[i].value.index(), variables[i].value.index());
    if (const auto* matrix = std::get_if<Eigen::MatrixXd>(&variables[i].value)) {
      const auto& back = std::get<Eigen::MatrixXd>(read[i].value);
      ASSERT_EQ(back.rows(), matrix->rows());
      ASSERT_EQ(back.cols(), matrix->cols());
      // memcmp is undefined for null pointers even with a zero length: an empty matrix has none.
      const std::size_t bytes = sizeof(double) * static_cast<std::size_t>(matrix->size());
      if (bytes > 0) {
        EXPECT_EQ(std::memcmp(back.data(), matrix->data(), bytes), 0);
      }
    } else {
      EXPECT_TRUE(read[i].value == variables[i].value);
    }
  }
  EXPECT_THROW(read_mat_file(path("none.mat")), InputError);
  {
    std::ofstream text(path("not.mat"));
    text << "not a mat file\n";
  }
  EXPECT_THROW(read_mat_file(path("not.mat")), InputError);
}

}  // namespace
}  // namespace cmfm::test
