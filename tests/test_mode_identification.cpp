// Mode shapes on the nodes and the identification of modes (cmfm/modal/mode_shape.hpp,
// cmfm/modal/mode_identification.hpp): a slave node's motion against the rigid-body closed form
// u_s = u_m + theta_m x (x_s - x_m); the window example's modes against the thesis' description
// of them (Table 2.1: swing, in-plane, twist) and against their effective masses, which the
// labels do not use (they come from the node motion's geometry); the choice of a mode by index,
// drive and near:HZ, and every rejection of a malformed choice.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

TEST(NodeMotion, SlaveNodeFollowsItsMasterRigidly) {
  // A cantilever along x with a node on a rigid arm from its tip: the arm's node moves as
  // u_tip + theta_tip x r, r = (0, 0.1, 0.05) (small rotations).
  StraightMember member =
      straight_member(0.5, 5, Section::circular_tube("tube", 0.01, 0.001), steel(), End::clamped, End::free);
  const std::size_t tip = member.nodes.back();
  const Vector3 arm(0.0, 0.1, 0.05);
  const std::size_t slave = member.model.add_node("arm", member.model.nodes()[tip].position + arm);
  member.model.add_rigid_link({"link", tip, slave});
  const System system = assemble(member.model);
  ModalOptions options;
  options.count = 4;
  const ModalBasis modes = undamped_modes(system, options);
  for (int i = 0; i < modes.count(); ++i) {
    const Eigen::MatrixXcd motion = node_motion(system, modes.shapes.col(i).cast<std::complex<double>>());
    const Eigen::Vector3d u_tip = motion.row(static_cast<Eigen::Index>(tip)).leftCols<3>().real().transpose();
    const Eigen::Vector3d theta_tip =
        motion.row(static_cast<Eigen::Index>(tip)).rightCols<3>().real().transpose();
    const Eigen::Vector3d expected = u_tip + theta_tip.cross(arm);
    const Eigen::Vector3d u_slave =
        motion.row(static_cast<Eigen::Index>(slave)).leftCols<3>().real().transpose();
    // Round-off of a 6 x 6 product: 1e-12 of the motion.
    EXPECT_LT((u_slave - expected).norm(), 1e-12 * (u_tip.norm() + theta_tip.norm())) << i;
    // The clamped root does not move.
    EXPECT_EQ(motion.row(static_cast<Eigen::Index>(member.nodes.front())).norm(), 0.0);
  }
  EXPECT_THROW(node_motion(system, Eigen::VectorXcd::Zero(3)), InputError);
}

struct Window {
  ModelFile file;
  System system;
  ModalBasis modes;
  ModeIdentification identification;
};

Window window(const std::string& settings = "") {
  LoadOptions load;
  if (!settings.empty())
    load.parameter_overrides["W"] = std::stod(settings);
  ModelFile file = load_model_file(std::string(CMFM_SOURCE_DIR) + "/examples/window_cmfm.yaml", load);
  System system = assemble(file.model);
  ModalOptions options;
  options.count = 6;
  ModalBasis modes = undamped_modes(system, options);
  ModeIdentification identification =
      identify_modes(file.model, system, transducer_matrices(file.model, system), modes, file.drive);
  return {std::move(file), std::move(system), std::move(modes), std::move(identification)};
}

TEST(ModeIdentification, WindowModesAreSwingInPlaneAndTwist) {
  const Window w = window();
  // The window lies in the x-z plane: its normal is y; it is its own mirror about x = 0 and y = 0.
  ASSERT_TRUE(w.identification.symmetry.plane_normal);
  EXPECT_NEAR(std::abs(w.identification.symmetry.plane_normal->y()), 1.0, 1e-12);
  ASSERT_EQ(w.identification.symmetry.mirrors.size(), 2u);
  const auto& labels = w.identification.modes;
  EXPECT_EQ(labels[0].label, "Coriolis for drive, out-of-plane swing");
  EXPECT_EQ(labels[1].label, "in-plane, antisymmetric");
  EXPECT_EQ(labels[2].label, "drive, out-of-plane twist");
  EXPECT_EQ(w.identification.drive_mode, 2);
  EXPECT_EQ(w.identification.coriolis_mode, 0);
  // The same modes by their effective masses (examples/window_cmfm.yaml): the swing moves the
  // casing in y and Rx, the in-plane mode in x and Ry, the twist in Rz only.
  const auto effective = effective_modal_masses(w.system, w.modes);
  Eigen::Index dominant = 0;
  effective.row(0).maxCoeff(&dominant);
  EXPECT_EQ(dominant, 1);  // y (kg, larger than the Rx inertia in kg m^2)
  effective.row(1).maxCoeff(&dominant);
  EXPECT_EQ(dominant, 0);  // x
  effective.row(2).maxCoeff(&dominant);
  EXPECT_EQ(dominant, 5);  // Rz
  // Out-of-plane modes move in y alone: the share is 1 to round-off, the in-plane mode's 0.
  EXPECT_NEAR(*labels[0].out_of_plane, 1.0, 1e-12);
  EXPECT_NEAR(*labels[1].out_of_plane, 0.0, 1e-12);
  // M_act excites the twist and not the swing (a moment about z; the swing is symmetric).
  const Eigen::Index moment = transducer_matrices(w.file.model, w.system).input("M_act");
  EXPECT_DOUBLE_EQ(labels[2].input_participation(moment), 1.0);
  // Zero by symmetry; the eigensolver's vectors (Ritz tolerance 1e-10) leave 2.5e-9 of it. 1e-7
  // is still far below a share that could make the swing a drive candidate (kAmbiguityShare).
  EXPECT_LT(labels[0].input_participation(moment), 1e-7);
}

TEST(ModeChoice, ByIndexDriveAndFrequency) {
  const Window w = window();
  EXPECT_EQ(choose_mode("2", "--mode", w.identification, w.modes).index, 1);
  const ModeChoice drive = choose_mode("drive", "--mode", w.identification, w.modes);
  EXPECT_EQ(drive.index, 2);
  EXPECT_TRUE(drive.doubts.empty());
  EXPECT_EQ(choose_mode("near:60", "--mode", w.identification, w.modes).index, 1);  // 64.7 Hz
  // 52 Hz lies 12.3 Hz from the swing and 12.7 Hz from the in-plane mode: ambiguous.
  EXPECT_FALSE(choose_mode("near:52.2", "--mode", w.identification, w.modes).doubts.empty());
  // The in-plane mode is not seen by the y sensors.
  const TransducerMatrices transducers = transducer_matrices(w.file.model, w.system);
  const ModeChoice unseen = choose_mode("2", "--mode", w.identification, w.modes,
                                        {transducers.output("s1"), transducers.output("s2")});
  ASSERT_EQ(unseen.doubts.size(), 1u);
  EXPECT_NE(unseen.doubts[0].find("barely seen by s1, s2"), std::string::npos) << unseen.doubts[0];
  for (const std::string bad : {"0", "7", "abc", "", "near:", "near:-3", "near:x", "near:inf", "-1"})
    EXPECT_THROW(choose_mode(bad, "--mode", w.identification, w.modes), InputError) << bad;
  ModeIdentification without_drive = w.identification;
  without_drive.drive.clear();
  without_drive.drive_mode.reset();
  try {
    choose_mode("drive", "--mode", without_drive, w.modes);
    FAIL() << "drive without a drive was accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("names no drive"), std::string::npos) << error.what();
  }
}

TEST(ModeChoice, DriveFollowsTheTwistWhenItCrossesTheInPlaneMode) {
  // A wide window (W = 0.3 m) puts the in-plane symmetric mode below the twist: the index of
  // the twist changes from 3 to 4, the drive choice follows it.
  const Window narrow = window(), wide = window("0.3");
  EXPECT_EQ(choose_mode("drive", "--mode", narrow.identification, narrow.modes).index, 2);
  EXPECT_EQ(choose_mode("drive", "--mode", wide.identification, wide.modes).index, 3);
  EXPECT_EQ(wide.identification.modes[2].label, "in-plane, symmetric");
  EXPECT_EQ(wide.identification.modes[3].label, "drive, out-of-plane twist");
}

TEST(ModeShapeVtu, RefusesBadOptionsAndShapes) {
  const Window w = window();
  const ModeShape shape = mode_shape(w.file.model, w.system, w.modes, 0);
  // The largest translation is kDisplayFraction of the model's size.
  double largest = 0;
  for (Eigen::Index i = 0; i < shape.node_motion.rows(); ++i)
    largest = std::max(largest, shape.node_motion.row(i).leftCols<3>().norm());
  EXPECT_NEAR(largest, kDisplayFraction * model_size(w.file.model), 1e-15);
  VtuOptions options;
  options.ring_points = 2;
  EXPECT_THROW(mode_shape_vtu(w.file.model, shape, options), InputError);
  ModeShape wrong = shape;
  wrong.node_motion = Eigen::MatrixXcd::Zero(3, 6);
  EXPECT_THROW(mode_shape_vtu(w.file.model, wrong, {}), InputError);
  EXPECT_THROW(mode_shape(w.file.model, w.system, w.modes, 6), InputError);
  const std::filesystem::path directory = std::filesystem::temp_directory_path() / "cmfm_vtu_duplicate";
  std::filesystem::remove_all(directory);
  EXPECT_THROW(write_mode_shapes_vtu(w.file.model, {shape, shape}, directory.string()), InputError);
  EXPECT_FALSE(std::filesystem::exists(directory));
}

}  // namespace
}  // namespace cmfm::test
