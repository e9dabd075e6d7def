#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/KLUSupport>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>

#include "../assembly/mechanism.hpp"
#include "cmfm/error.hpp"
#include "cmfm/modal/undamped_modes.hpp"

namespace cmfm {

double ModalBasis::omega(int i) const {
  const double lambda = eigenvalues[i];
  return lambda >= 0 ? std::sqrt(lambda) : -std::sqrt(-lambda);
}

double ModalBasis::frequency_hz(int i) const {
  return omega(i) / (2.0 * M_PI);
}

using detail::format_number;
using detail::ShiftInvertOperator;

double default_zero_eigenvalue(const System& system) {
  return detail::zero_eigenvalue_threshold(system.stiffness.free, system.mass.free);
}

void check_mechanisms(const System& system, const ProgressCallback& progress) {
  // Seven modes tell: a supported model may have no zero mode, a free one six. The eigenvalues
  // are judged against 1 and 100 round-offs, so a Ritz tolerance of 1e-8 suffices; on a mesh
  // whose lowest modes are lost in round-off (1e5 elements) the Lanczos restarts for twelve
  // modes at 1e-10 took most of the time.
  ModalOptions options;
  options.count = std::min<int>(7, static_cast<int>(system.size()) - 1);
  options.tolerance = 1e-8;
  if (options.count >= 1)
    undamped_modes(system, options, progress);
}

ModalBasis undamped_modes(const System& system, const ModalOptions& options,
                          const ProgressCallback& progress) {
  const long n = static_cast<long>(system.size());
  if (options.count < 1 || options.count >= n) {
    throw InputError("undamped modes",
                     "asked for " + std::to_string(options.count) + " modes of a model with " +
                         std::to_string(n) + " free DOFs",
                     "ask for at least 1 and fewer than the number of free DOFs");
  }
  if (!std::isfinite(options.shift) || !std::isfinite(options.mass_flow) ||
      !std::isfinite(options.pressure)) {
    throw InputError("undamped modes", "the shift, mass flow or pressure is not finite",
                     "give finite values");
  }
  if (!(options.tolerance > 0) || !std::isfinite(options.tolerance)) {
    throw InputError("undamped modes", "the tolerance must be positive and finite",
                     "give a tolerance such as 1e-10");
  }
  if (options.coriolis_correction_terms < 1 || options.coriolis_correction_terms > 3) {
    throw InputError("undamped modes", "coriolis_correction_terms must be 1, 2 or 3",
                     "give the number of terms of the correction per mode");
  }
  if (options.max_iterations < 1) {
    throw InputError("undamped modes", "max_iterations must be at least 1",
                     "give the number of Lanczos restarts allowed");
  }
  if (options.zero_eigenvalue &&
      !(*options.zero_eigenvalue >= 0 && std::isfinite(*options.zero_eigenvalue))) {
    throw InputError("undamped modes", "the zero-eigenvalue threshold must be zero or positive and finite",
                     "leave it unset for the default");
  }
  SparseMatrix stiffness = system.stiffness.free;
  if (options.mass_flow != 0.0 || options.pressure != 0.0) {
    const SparseMatrix flow =
        system.operating_stiffness(options.mass_flow, options.pressure) - system.stiffness.free;
    const SparseMatrix flow_transpose = flow.transpose();
    stiffness += 0.5 * (flow + flow_transpose);
  }
  const SparseMatrix& mass = system.mass.free;

  ShiftInvertOperator op(stiffness, mass, progress);
  Spectra::SparseSymMatProd<double> mass_op(mass);
  const long ncv = std::min<long>(n, std::max<long>(2 * options.count + 1, 20));
  Spectra::SymGEigsShiftSolver<ShiftInvertOperator, Spectra::SparseSymMatProd<double>,
                               Spectra::GEigsMode::ShiftInvert>
      solver(op, mass_op, options.count, ncv, options.shift);
  solver.init();
  const long converged = solver.compute(Spectra::SortRule::LargestMagn, options.max_iterations,
                                        options.tolerance, Spectra::SortRule::SmallestAlge);
  if (solver.info() != Spectra::CompInfo::Successful) {
    throw NumericalError("undamped modes",
                         "the eigensolver did not converge: " + std::to_string(converged) + " of " +
                             std::to_string(options.count) + " modes met the tolerance " +
                             format_number(options.tolerance, 3) + " after " +
                             std::to_string(solver.num_iterations()) + " restarts",
                         "raise ModalOptions::max_iterations, loosen the tolerance, or move the shift nearer "
                         "the wanted modes");
  }

  ModalBasis basis;
  basis.eigenvalues = solver.eigenvalues();
  basis.shapes = solver.eigenvectors();
  basis.iterations = static_cast<int>(solver.num_iterations());
  basis.operations = op.operations();
  // Mass-normalise explicitly (Spectra's vectors are B-orthonormal to its own tolerance).
  for (long i = 0; i < basis.shapes.cols(); ++i) {
    const double modal_mass = basis.shapes.col(i).dot(mass * basis.shapes.col(i));
    basis.shapes.col(i) /= std::sqrt(modal_mass);
  }

  const int corrected = std::clamp(options.coriolis_correction, 0, basis.count());
  basis.coriolis_correction_terms = options.coriolis_correction_terms;
  if (corrected > 0) {
    const int terms = options.coriolis_correction_terms;
    const Eigen::MatrixXd loads = system.coriolis.free * basis.shapes.leftCols(corrected);
    basis.coriolis_correction.resize(n, corrected * terms);
    for (int i = 0; i < corrected; ++i) {
      op.perform_op(loads.col(i).data(), basis.coriolis_correction.col(i * terms).data());
      for (int t = 1; t < terms; ++t) {
        const Eigen::VectorXd load = mass * basis.coriolis_correction.col(i * terms + t - 1);
        op.perform_op(load.data(), basis.coriolis_correction.col(i * terms + t).data());
      }
    }
  }

  if (options.check_mechanisms) {
    detail::check_zero_energy_modes(stiffness, mass, system.dofs, system.rigid_influence, basis.eigenvalues,
                                    basis.shapes, options.zero_eigenvalue);
  }
  return basis;
}

Matrix6 rigid_body_mass(const System& system) {
  const Eigen::MatrixXd casing_coupling(system.mass.casing);
  const Eigen::MatrixXd& influence = system.rigid_influence;
  const Eigen::MatrixXd carried = system.mass.free * influence;
  Matrix6 out = influence.transpose() * carried + influence.transpose() * casing_coupling +
                casing_coupling.transpose() * influence;
  out += system.mass.casing_casing;
  return out;
}

Eigen::Matrix<double, Eigen::Dynamic, 6> effective_modal_masses(const System& system,
                                                                const ModalBasis& modes) {
  const Eigen::MatrixXd participation =
      modes.shapes.transpose() *
      (system.mass.free * system.rigid_influence + Eigen::MatrixXd(system.mass.casing));
  return participation.cwiseAbs2();
}

}  // namespace cmfm
