// Two-node 3D beam: frame, interdependent interpolation shape functions, stiffness and mass.
// Shape functions: Friedman & Kosmatka (1993), Computers & Structures 47(3), 473-481.
#include <cmath>

#include "cmfm/elements/element_matrices.hpp"
#include "cmfm/error.hpp"
#include "quadrature.hpp"

namespace cmfm {

Matrix3 cross_matrix(const Vector3& v) {
  Matrix3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Matrix3 beam_frame(const Vector3& node_a, const Vector3& node_b, const Vector3& orientation,
                   const std::string& element) {
  const Vector3 axis = node_b - node_a;
  const double length = axis.norm();
  if (!(length > 0)) {
    throw InputError("element '" + element + "'", "has zero length", "connect two distinct points",
                     {Entity::Kind::element, element});
  }
  const Vector3 x = axis / length;
  const Vector3 y_raw = orientation - orientation.dot(x) * x;
  if (!(orientation.norm() > 0) || y_raw.norm() < 1e-6 * orientation.norm()) {
    throw InputError("element '" + element + "'", "orientation vector is parallel to the element axis",
                     "give an orientation vector (the local y direction) that is not parallel to the element",
                     {Entity::Kind::element, element});
  }
  const Vector3 y = y_raw.normalized();
  Matrix3 lambda;
  lambda.row(0) = x;
  lambda.row(1) = y;
  lambda.row(2) = x.cross(y);
  return lambda;
}

Matrix12 rotate_to_global(const Matrix12& local, const Matrix3& lambda) {
  // T = blockdiag(lambda x 4); T^T k T done block by block to avoid 12x12 products with zeros.
  Matrix12 global;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      global.block<3, 3>(3 * i, 3 * j) = lambda.transpose() * local.block<3, 3>(3 * i, 3 * j) * lambda;
  return global;
}

BeamShape::BeamShape(double length, double phi_y, double phi_z)
    : length_(length), phi_y_(phi_y), phi_z_(phi_z) {}

namespace {
// The four bending functions of one plane at xi for shear parameter phi (mu = 1 / (1 + phi)):
// displacement N (v1, theta1, v2, theta2), its x-derivative, rotation M and its x-derivative.
struct PlaneFunctions {
  double n[4], dn[4], m[4], dm[4];
};
PlaneFunctions plane_functions(double xi, double length, double phi) {
  const double mu = 1.0 / (1.0 + phi), L = length, x2 = xi * xi, x3 = x2 * xi;
  PlaneFunctions f{};
  f.n[0] = mu * (2 * x3 - 3 * x2 - phi * xi + 1 + phi);
  f.n[1] = L * mu * (x3 - (2 + phi / 2) * x2 + (1 + phi / 2) * xi);
  f.n[2] = -mu * (2 * x3 - 3 * x2 - phi * xi);
  f.n[3] = L * mu * (x3 - (1 - phi / 2) * x2 - (phi / 2) * xi);
  f.dn[0] = mu * (6 * x2 - 6 * xi - phi) / L;
  f.dn[1] = mu * (3 * x2 - (4 + phi) * xi + 1 + phi / 2);
  f.dn[2] = -f.dn[0];
  f.dn[3] = mu * (3 * x2 - (2 - phi) * xi - phi / 2);
  f.m[0] = 6 * mu / L * (x2 - xi);
  f.m[1] = mu * (3 * x2 - (4 + phi) * xi + 1 + phi);
  f.m[2] = -f.m[0];
  f.m[3] = mu * (3 * x2 - (2 - phi) * xi);
  f.dm[0] = 6 * mu / (L * L) * (2 * xi - 1);
  f.dm[1] = mu * (6 * xi - (4 + phi)) / L;
  f.dm[2] = -f.dm[0];
  f.dm[3] = mu * (6 * xi - (2 - phi)) / L;
  return f;
}

// Local DOF columns of the x-y plane (v1, rz1, v2, rz2) and of the x-z plane (w1, ry1, w2, ry2).
constexpr int xy_dofs[4] = {1, 5, 7, 11};
constexpr int xz_dofs[4] = {2, 4, 8, 10};
// In the x-z plane ry = -dw/dx, so the rotation DOFs enter w with a minus sign and the
// translation DOFs enter ry with a minus sign.
constexpr double xz_sign_w[4] = {1, -1, 1, -1};
constexpr double xz_sign_r[4] = {-1, 1, -1, 1};
}  // namespace

Matrix3x12 BeamShape::translation(double xi) const {
  Matrix3x12 n = Matrix3x12::Zero();
  n(0, 0) = 1 - xi;
  n(0, 6) = xi;
  const PlaneFunctions fy = plane_functions(xi, length_, phi_y_);
  const PlaneFunctions fz = plane_functions(xi, length_, phi_z_);
  for (int k = 0; k < 4; ++k) {
    n(1, xy_dofs[k]) = fy.n[k];
    n(2, xz_dofs[k]) = xz_sign_w[k] * fz.n[k];
  }
  return n;
}

Matrix3x12 BeamShape::translation_derivative(double xi) const {
  Matrix3x12 n = Matrix3x12::Zero();
  n(0, 0) = -1 / length_;
  n(0, 6) = 1 / length_;
  const PlaneFunctions fy = plane_functions(xi, length_, phi_y_);
  const PlaneFunctions fz = plane_functions(xi, length_, phi_z_);
  for (int k = 0; k < 4; ++k) {
    n(1, xy_dofs[k]) = fy.dn[k];
    n(2, xz_dofs[k]) = xz_sign_w[k] * fz.dn[k];
  }
  return n;
}

Matrix3x12 BeamShape::rotation(double xi) const {
  Matrix3x12 r = Matrix3x12::Zero();
  r(0, 3) = 1 - xi;
  r(0, 9) = xi;
  const PlaneFunctions fy = plane_functions(xi, length_, phi_y_);
  const PlaneFunctions fz = plane_functions(xi, length_, phi_z_);
  for (int k = 0; k < 4; ++k) {
    r(1, xz_dofs[k]) = xz_sign_r[k] * fz.m[k];
    r(2, xy_dofs[k]) = fy.m[k];
  }
  return r;
}

Matrix3x12 BeamShape::rotation_derivative(double xi) const {
  Matrix3x12 r = Matrix3x12::Zero();
  r(0, 3) = -1 / length_;
  r(0, 9) = 1 / length_;
  const PlaneFunctions fy = plane_functions(xi, length_, phi_y_);
  const PlaneFunctions fz = plane_functions(xi, length_, phi_z_);
  for (int k = 0; k < 4; ++k) {
    r(1, xz_dofs[k]) = xz_sign_r[k] * fz.dm[k];
    r(2, xy_dofs[k]) = fy.dm[k];
  }
  return r;
}

BeamProperties BeamProperties::of(const Model& model, const Beam& beam) {
  const Section& section = model.sections()[beam.section];
  const Material& material = model.materials()[beam.material];
  BeamProperties p;
  p.length = (model.nodes()[beam.nodes[1]].position - model.nodes()[beam.nodes[0]].position).norm();
  p.youngs_modulus = material.youngs_modulus;
  p.shear_modulus = material.shear_modulus;
  p.density = material.density;
  p.area = section.area();
  p.second_moment_y = section.second_moment_y();
  p.second_moment_z = section.second_moment_z();
  p.torsion_constant = section.torsion_constant();
  p.theory = beam.theory;
  p.rotary_inertia = beam.rotary_inertia;
  if (beam.theory == BeamTheory::timoshenko) {
    p.shear_area_y = section.shear_area(1, material.poisson_ratio());
    p.shear_area_z = section.shear_area(2, material.poisson_ratio());
  }
  return p;
}

BeamShape BeamProperties::shape() const {
  // phi = 12 E I / (G A_s L^2); a zero shear area means rigid in shear (phi = 0).
  auto phi = [&](double second_moment, double shear_area) {
    if (theory == BeamTheory::euler_bernoulli || shear_area <= 0)
      return 0.0;
    return 12.0 * youngs_modulus * second_moment / (shear_modulus * shear_area * length * length);
  };
  return BeamShape(length, phi(second_moment_z, shear_area_y), phi(second_moment_y, shear_area_z));
}

Matrix12 beam_local_stiffness(const BeamProperties& beam) {
  const BeamShape shape = beam.shape();
  const double E = beam.youngs_modulus, G = beam.shear_modulus, L = beam.length;
  const bool shear = beam.theory == BeamTheory::timoshenko;
  Matrix12 k = Matrix12::Zero();
  for (const auto& point : detail::gauss5()) {
    const Matrix3x12 du = shape.translation_derivative(point.xi);
    const Matrix3x12 r = shape.rotation(point.xi);
    const Matrix3x12 dr = shape.rotation_derivative(point.xi);
    const double w = point.weight * L;
    // Axial EA u'^2, torsion GJ rx'^2, bending EIy ry'^2 + EIz rz'^2.
    k += w * (E * beam.area * du.row(0).transpose() * du.row(0) +
              G * beam.torsion_constant * dr.row(0).transpose() * dr.row(0) +
              E * beam.second_moment_y * dr.row(1).transpose() * dr.row(1) +
              E * beam.second_moment_z * dr.row(2).transpose() * dr.row(2));
    if (shear) {
      // Shear strains gamma_xy = v' - rz and gamma_xz = w' + ry.
      if (beam.shear_area_y > 0) {
        const Eigen::Matrix<double, 1, 12> gamma_xy = du.row(1) - r.row(2);
        k += w * G * beam.shear_area_y * gamma_xy.transpose() * gamma_xy;
      }
      if (beam.shear_area_z > 0) {
        const Eigen::Matrix<double, 1, 12> gamma_xz = du.row(2) + r.row(1);
        k += w * G * beam.shear_area_z * gamma_xz.transpose() * gamma_xz;
      }
    }
  }
  return 0.5 * (k + k.transpose());
}

Matrix12 beam_local_mass(const BeamProperties& beam) {
  const BeamShape shape = beam.shape();
  const double rho = beam.density, L = beam.length;
  // The torsional inertia rho (Iy + Iz) is always kept: without it the twist DOFs would have no
  // mass. rotary_inertia switches only the bending terms rho Iy, rho Iz (Rayleigh's correction).
  const double on = beam.rotary_inertia ? 1.0 : 0.0;
  const Eigen::Vector3d rotary(beam.second_moment_y + beam.second_moment_z, on * beam.second_moment_y,
                               on * beam.second_moment_z);
  Matrix12 m = Matrix12::Zero();
  for (const auto& point : detail::gauss5()) {
    const Matrix3x12 n = shape.translation(point.xi);
    const Matrix3x12 r = shape.rotation(point.xi);
    m += point.weight * L * rho * (beam.area * n.transpose() * n + r.transpose() * rotary.asDiagonal() * r);
  }
  return 0.5 * (m + m.transpose());
}

Matrix12 beam_local_geometric_stiffness(const BeamProperties& beam, double axial_force) {
  const BeamShape shape = beam.shape();
  Matrix12 k = Matrix12::Zero();
  for (const auto& point : detail::gauss5()) {
    const Matrix3x12 du = shape.translation_derivative(point.xi);
    k += point.weight * beam.length * (du.row(1).transpose() * du.row(1) + du.row(2).transpose() * du.row(2));
  }
  return axial_force * 0.5 * (k + k.transpose());
}

}  // namespace cmfm
