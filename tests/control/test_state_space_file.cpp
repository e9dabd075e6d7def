// The state-space file both programs share (cmfm/control/state_space_file.hpp): one schema, the
// same keys and values in .json and .mat, read back whole; foreign files with only the matrices and
// names; and every refusal at its key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "cmfm/control/state_space_file.hpp"
#include "cmfm/error.hpp"
#include "cmfm/io/mat_file.hpp"

namespace {

using cmfm::control::read_state_space;
using cmfm::control::StateSpaceFile;
using cmfm::control::write_state_space;

class StateSpaceFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    directory_ = std::filesystem::temp_directory_path() /
                 ("cmfm_state_space_file_" + std::to_string(::getpid()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(directory_);
    std::filesystem::create_directories(directory_);
  }
  void TearDown() override { std::filesystem::remove_all(directory_); }
  std::string path(const std::string& name) const { return (directory_ / name).string(); }
  std::string write_text(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }

 private:
  std::filesystem::path directory_;
};

// Two states, two inputs, one output, and every optional field set to a value that is not its
// default, so that a field the writer or the reader forgets shows.
StateSpaceFile example() {
  StateSpaceFile file;
  file.system.model.A = (Eigen::MatrixXd(2, 2) << 0.0, 1.0, -3.9e5, -1.25).finished();
  file.system.model.B = (Eigen::MatrixXd(2, 2) << 0.0, 0.0, 2.5, -1.0 / 3.0).finished();
  file.system.model.C = (Eigen::MatrixXd(1, 2) << 1e-3, 0.0).finished();
  file.system.model.D = (Eigen::MatrixXd(1, 2) << 0.0, 7e-9).finished();
  file.system.input_names = {"M_act", "a0.y"};
  file.system.output_names = {"y_act"};
  file.state_names = {"z1", "dz1"};
  file.state_units = {"kg^0.5 m", "kg^0.5 m/s"};
  file.input_units = {"N m", "m/s^2"};
  file.output_units = {"m"};
  file.mass_flow_kg_s = 0.0125;
  file.pressure_pa = 2e5;
  file.fluid_density_kg_m3 = 998.2;
  file.modal_frequencies_hz = {99.39};
  file.reference_point_m = Eigen::Vector3d(0.01, -0.02, 0.125);
  file.damping = "modal, Q=1000";
  file.static_correction = true;
  cmfm::control::StabilityRecord stability;
  stability.stable = false;
  stability.checked = "eigenvalues of the state matrix A";
  stability.eigenvalues_checked = 2;
  stability.max_growth_rate_1_s = 0.5;
  stability.stiffness_positive_definite = false;
  stability.divergence_outside_basis = false;
  stability.unstable_eigenvalues = {{0.5, 0.0}, {0.25, 612.0}};
  file.stability = stability;
  file.model = "window_cmfm.yaml";
  file.description = "a test of every field";
  return file;
}

void expect_equal(const StateSpaceFile& read, const StateSpaceFile& written) {
  // Exact: both formats store doubles in binary (.mat) or with 17 significant digits (JSON), which
  // round-trips every double.
  EXPECT_EQ(read.system.model.A, written.system.model.A);
  EXPECT_EQ(read.system.model.B, written.system.model.B);
  EXPECT_EQ(read.system.model.C, written.system.model.C);
  EXPECT_EQ(read.system.model.D, written.system.model.D);
  EXPECT_EQ(read.system.model.sample_time, 0.0);
  EXPECT_EQ(read.system.input_names, written.system.input_names);
  EXPECT_EQ(read.system.output_names, written.system.output_names);
  EXPECT_EQ(read.state_names, written.state_names);
  EXPECT_EQ(read.state_units, written.state_units);
  EXPECT_EQ(read.input_units, written.input_units);
  EXPECT_EQ(read.output_units, written.output_units);
  EXPECT_EQ(read.mass_flow_kg_s, written.mass_flow_kg_s);
  EXPECT_EQ(read.pressure_pa, written.pressure_pa);
  EXPECT_EQ(read.fluid_density_kg_m3, written.fluid_density_kg_m3);
  EXPECT_EQ(read.modal_frequencies_hz, written.modal_frequencies_hz);
  EXPECT_EQ(read.reference_point_m, written.reference_point_m);
  EXPECT_EQ(read.damping, written.damping);
  EXPECT_EQ(read.static_correction, written.static_correction);
  EXPECT_EQ(read.model, written.model);
  EXPECT_EQ(read.description, written.description);
  ASSERT_EQ(read.stability.has_value(), written.stability.has_value());
  if (read.stability) {
    EXPECT_EQ(read.stability->stable, written.stability->stable);
    EXPECT_EQ(read.stability->checked, written.stability->checked);
    EXPECT_EQ(read.stability->eigenvalues_checked, written.stability->eigenvalues_checked);
    EXPECT_EQ(read.stability->max_growth_rate_1_s, written.stability->max_growth_rate_1_s);
    EXPECT_EQ(read.stability->stiffness_positive_definite, written.stability->stiffness_positive_definite);
    EXPECT_EQ(read.stability->divergence_outside_basis, written.stability->divergence_outside_basis);
    EXPECT_EQ(read.stability->unstable_eigenvalues, written.stability->unstable_eigenvalues);
  }
}

// The message of the InputFileError `action` throws, with its place.
template <class Action>
std::string file_error_of(Action action) {
  try {
    action();
  } catch (const cmfm::InputFileError& error) {
    return error.location().str() + ": " + error.problem();
  }
  return "(no InputFileError)";
}

TEST_F(StateSpaceFileTest, JsonAndMatRoundTripEveryField) {
  const StateSpaceFile written = example();
  for (const char* name : {"model.json", "model.mat"}) {
    SCOPED_TRACE(name);
    write_state_space(path(name), written);
    expect_equal(read_state_space(path(name)), written);
  }
  StateSpaceFile unchecked = example();
  unchecked.stability.reset();
  write_state_space(path("unchecked.mat"), unchecked);
  EXPECT_FALSE(read_state_space(path("unchecked.mat")).stability.has_value());
}

TEST_F(StateSpaceFileTest, BothFormatsHaveTheSameKeys) {
  write_state_space(path("model.json"), example());
  write_state_space(path("model.mat"), example());
  std::set<std::string> json_keys, mat_keys;
  std::ifstream in(path("model.json"));
  const nlohmann::json document = nlohmann::json::parse(in);
  for (const auto& item : document.items())
    json_keys.insert(item.key());
  for (const cmfm::MatVariable& variable : cmfm::read_mat_file(path("model.mat")))
    mat_keys.insert(variable.name);
  EXPECT_EQ(json_keys, mat_keys);
  for (const char* key : {"A",
                          "B",
                          "C",
                          "D",
                          "state_names",
                          "state_units",
                          "input_names",
                          "input_units",
                          "output_names",
                          "output_units",
                          "mass_flow_kg_s",
                          "pressure_pa",
                          "fluid_density_kg_m3",
                          "modal_frequencies_hz",
                          "reference_point_m",
                          "damping",
                          "static_correction",
                          "stable",
                          "format",
                          "format_version"})
    EXPECT_TRUE(json_keys.count(key)) << key;
}

TEST_F(StateSpaceFileTest, AForeignFileWithOnlyMatricesAndNamesReads) {
  // What python-control or a hand-written script saves: no units, no state names, dt = 0.
  const std::string file =
      write_text("foreign.json", R"({"A": [[-1.0]], "B": [[1.0]], "C": [[2.0]], "D": [[0.0]],
    "input_names": ["u"], "output_names": ["y"], "dt": 0})");
  const StateSpaceFile read = read_state_space(file);
  EXPECT_EQ(read.system.model.C(0, 0), 2.0);
  EXPECT_EQ(read.state_names, std::vector<std::string>{"x1"});
  EXPECT_EQ(read.state_units, std::vector<std::string>{""});
  EXPECT_EQ(read.input_units, std::vector<std::string>{""});
  EXPECT_FALSE(read.stability.has_value());
  EXPECT_EQ(read.mass_flow_kg_s, 0.0);
  // A .mat file with the matrices and a name cell only.
  cmfm::write_mat_file(path("foreign.mat"), {{"A", Eigen::MatrixXd::Constant(1, 1, -1.0)},
                                             {"B", Eigen::MatrixXd::Constant(1, 1, 1.0)},
                                             {"C", Eigen::MatrixXd::Constant(1, 1, 2.0)},
                                             {"D", Eigen::MatrixXd::Zero(1, 1)},
                                             {"input_names", std::string("u")},
                                             {"output_names", std::vector<std::string>{"y"}}});
  EXPECT_EQ(read_state_space(path("foreign.mat")).system.input_names, std::vector<std::string>{"u"});
}

TEST_F(StateSpaceFileTest, ListsOfTheWrongLengthAreRefusedAtTheirKey) {
  const std::string file = write_text("units.json",
                                      "{\"A\": [[-1.0]], \"B\": [[1.0]], \"C\": [[2.0]], \"D\": [[0.0]],\n"
                                      " \"input_names\": [\"u\"], \"output_names\": [\"y\"],\n"
                                      " \"input_units\": [\"N\", \"m\"]}");
  EXPECT_EQ(file_error_of([&] { read_state_space(file); }),
            file + ":3:2: 'input_units' has 2 entries for 1 inputs");
  const std::string names = write_text("names.json",
                                       "{\"A\": [[-1.0]], \"B\": [[1.0]], \"C\": [[2.0]], \"D\": [[0.0]],\n"
                                       " \"input_names\": [\"u\", 3], \"output_names\": [\"y\"]}");
  EXPECT_EQ(file_error_of([&] { read_state_space(names); }),
            names + ":2:2: 'input_names' has an entry that is not a string");
  const std::string point = write_text("point.json",
                                       "{\"A\": [[-1.0]], \"B\": [[1.0]], \"C\": [[2.0]], \"D\": [[0.0]],\n"
                                       " \"input_names\": [\"u\"], \"output_names\": [\"y\"],\n"
                                       "  \"reference_point_m\": [0, 1]}");
  EXPECT_EQ(file_error_of([&] { read_state_space(point); }),
            point + ":3:3: 'reference_point_m' is not three finite numbers");
}

TEST_F(StateSpaceFileTest, AnotherFormatOrVersionIsRefused) {
  const std::string version = write_text("v2.json",
                                         "{\"format\": \"cmfm state space\",\n \"format_version\": 2,\n"
                                         " \"A\": [], \"B\": [], \"C\": [], \"D\": [],"
                                         " \"input_names\": [], \"output_names\": []}");
  EXPECT_EQ(file_error_of([&] { read_state_space(version); }),
            version + ":2:2: format_version 2 is not one this cmfm reads (1)");
  const std::string format = write_text("other.json",
                                        "{\"format\": \"something else\", \"A\": [], \"B\": [], "
                                        "\"C\": [], \"D\": [], \"input_names\": [], \"output_names\": []}");
  EXPECT_EQ(file_error_of([&] { read_state_space(format); }),
            format + ":1:2: the file's format is not 'cmfm state space'");
}

TEST_F(StateSpaceFileTest, WritingRefusesWhatCannotBeReadBack) {
  StateSpaceFile file = example();
  file.input_units.pop_back();
  EXPECT_THROW(write_state_space(path("short.json"), file), cmfm::InputError);
  EXPECT_FALSE(std::filesystem::exists(path("short.json")));
  file = example();
  file.mass_flow_kg_s = std::nan("");
  EXPECT_THROW(write_state_space(path("nan.mat"), file), cmfm::InputError);
  EXPECT_FALSE(std::filesystem::exists(path("nan.mat")));
  EXPECT_THROW(write_state_space(path("model.txt"), example()), cmfm::InputError);
  EXPECT_FALSE(std::filesystem::exists(path("model.txt")));
}

TEST_F(StateSpaceFileTest, AnEmptySystemRoundTrips) {
  // A static gain: no states; the empty A, B, C keep their widths through both formats.
  StateSpaceFile file;
  file.system.model.A.resize(0, 0);
  file.system.model.B.resize(0, 1);
  file.system.model.C.resize(1, 0);
  file.system.model.D = Eigen::MatrixXd::Constant(1, 1, 4.0);
  file.system.input_names = {"u"};
  file.system.output_names = {"y"};
  file.input_units = {"N"};
  file.output_units = {"m"};
  for (const char* name : {"gain.json", "gain.mat"}) {
    SCOPED_TRACE(name);
    write_state_space(path(name), file);
    const StateSpaceFile read = read_state_space(path(name));
    EXPECT_EQ(read.system.model.B.cols(), 1);
    EXPECT_EQ(read.system.model.C.rows(), 1);
    EXPECT_EQ(read.system.model.D(0, 0), 4.0);
    EXPECT_EQ(read.input_units, file.input_units);
  }
}

}  // namespace
