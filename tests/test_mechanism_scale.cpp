// The mechanism check judges zero relative to the model's own scale (issue 13, section 3): a
// model whose frequencies are merely low is no mechanism, a real mechanism still is one, and the
// message gives the eigenvalues judged.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace cmfm::test {
namespace {

// The window example scaled to W = 2 m (its width; 0.0895 m in the file): a valid model whose
// lowest mode is 0.78 Hz (omega^2 = 24 rad^2/s^2). The old absolute threshold, 1e-13 max K_jj /
// M_jj = 219 rad^2/s^2 (short elements in the bends), called four modes zero. The test asks for a
// lowest eigenvalue below that old threshold (the case of the issue) that is still no mechanism.
TEST(MechanismScale, ScaledWindowIsNotAMechanism) {
  LoadOptions options;
  options.parameter_overrides["W"] = 2.0;
  const ModelFile file = load_model_file(
      (std::filesystem::path(CMFM_SOURCE_DIR) / "examples" / "window_cmfm.yaml").string(), options);
  const System system = assemble(file.model);
  EXPECT_NO_THROW(check_mechanisms(system));
  ModalOptions modal;
  modal.count = 4;
  ModalBasis modes;
  ASSERT_NO_THROW(modes = undamped_modes(system, modal));
  EXPECT_GT(modes.eigenvalues[0], 0.0);
  EXPECT_LT(modes.eigenvalues[0], 219.0);  // below the old threshold: the case the issue reports
}

// The hinge of test_support.hpp (two beams joined by a bushing free in rz) at two scales: the
// mechanism is found at both, and the message lists the eigenvalue judged in Hz.
TEST(MechanismScale, HingeIsAMechanismAtAnyScale) {
  for (const double scale : {1.0, 100.0}) {
    const Model model = hinged_beam_pair(scale);
    const System system = assemble(model);
    try {
      check_mechanisms(system);
      ADD_FAILURE() << "scale " << scale << ": the hinge was not reported";
    } catch (const MechanismError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find("1 zero-frequency modes"), std::string::npos) << message;
      EXPECT_NE(message.find("Hz (omega^2 = "), std::string::npos) << message;
      if (scale == 1.0) {  // at 100x the soft hinge mixes the beams' bending in
        EXPECT_NE(message.find("'c' (rz)"), std::string::npos) << message;
      }
    }
  }
}

// A free-free rod has six rigid-body modes and no more: allowed.
TEST(MechanismScale, FreeRodHasOnlyItsRigidBodyModes) {
  StraightMember member =
      straight_member(2.0, 20, Section::circular_rod("rod", 0.01), steel(), End::free, End::free);
  const System system = assemble(member.model);
  EXPECT_NO_THROW(check_mechanisms(system));
}

}  // namespace
}  // namespace cmfm::test
