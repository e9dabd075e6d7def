// cmfm_bench: times Model building, cmfm::assemble and cmfm::undamped_modes on two scalable
// model families and prints one JSON line of results on stdout (bench/run_benchmarks.sh collects
// them; bench/compare_scipy.py solves the same exported matrices with SciPy).
//
// Families:
//   lattice  an N x N x N grid of nodes joined along x, y and z by tube members of E straight tube
//            elements each (so K and M are far from banded), the nodes of the bottom face (z = 0)
//            clamped. DOFs = 6 N^2 (N - 1) (3 E - 2). The spacings differ in x, y and z
//            (0.100, 0.113, 0.127 m) so that no two modes are degenerate by symmetry.
//   loop     a window-shaped loop as in a Coriolis meter: a 6 mm x 0.5 mm stainless tube, legs
//            0.20 m high, 0.25 m wide, the two top corners rounded with a 30 mm radius, meshed
//            with equal short straight tube elements, water-filled, both feet clamped to the
//            casing. DOFs = 6 (elements - 1). With --loops K, K such windows side by side
//            (0.05 m apart in y, the k-th one 1.3 k % taller so that no two share a frequency),
//            each with 1/K of the DOFs: the same banded structure with K times longer elements.
// Both use stainless steel (E = 193 GPa, nu = 0.3, 8000 kg/m^3), the 6 mm x 0.5 mm tube and water
// (998 kg/m^3), so the fluid matrices (fluid mass, C1, N2, Np) are assembled too.
//
// Usage:
//   cmfm_bench --family lattice|loop [--dofs D | --n N] [--elements E] [--modes 20]
//              [--shift -1] [--export DIR] [--breakdown]
//   --dofs D      target number of free DOFs: the lattice takes the N nearest to it (with E
//                 elements per member, default 3), the loop the element count that gives D.
//   --n N         lattice nodes per side (instead of --dofs).
//   --elements E  elements per lattice member (default 3).
//   --loops K     number of windows of the loop family (default 1).
//   --modes K     number of modes (default 20).
//   --shift S     shift sigma [rad^2/s^2] of the shift-invert Lanczos method (default -1, the
//                 library default); compare_scipy.py must use the same one.
//   --export DIR  writes the MatrixMarket export (cmfm::export_matrix_market) into DIR after the
//                 timed phases.
//   --analyze-only  builds the model, assembles it without the steady-force static solve and
//                 prints only the CHOLMOD analysis of K - sigma M (ordering, nnz(L), flops): a
//                 quick estimate of the factorisation cost of a large case. No modes.
//   --breakdown   after the timed phases, times the parts of assembly and of the modal solve
//                 separately (DofMap, assembly without the steady-force static solve, CHOLMOD
//                 analysis / factorisation / one solve of K - sigma M, one product with M) and
//                 reports the CHOLMOD statistics (ordering, nnz(L), flops, supernodal).
//
// Output (one line): {"family":..., "dofs":..., "nnz":..., "build_s":..., "assembly_s":...,
// "modes_s":..., "peak_rss_mb":..., "frequencies_hz":[...], ...}. peak RSS is getrusage's
// ru_maxrss after the modal solve (before the export and the breakdown).
#include <sys/resource.h>

#include <Eigen/CholmodSupport>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cmfm/cmfm.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Peak resident set size of this process so far [MiB] (ru_maxrss is in KiB on Linux).
// User + system CPU time of this process so far [s]: compared with the wall time it shows
// whether a phase ran alone (CHOLMOD with OpenBLAS may use both cores).
double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

struct Options {
  std::string family;
  long target_dofs = 0;
  int lattice_n = 0;
  int elements_per_member = 3;
  int loops = 1;
  int modes = 20;
  double shift = -1.0;
  std::string export_dir;
  bool breakdown = false;
  bool analyze_only = false;
};

[[noreturn]] void usage(const std::string& problem) {
  std::fprintf(
      stderr,
      "cmfm_bench: %s\n"
      "usage: cmfm_bench --family lattice|loop [--dofs D | --n N] [--elements E] [--loops K] [--modes K]\n"
      "                  [--shift S] [--export DIR] [--breakdown] [--analyze-only]\n",
      problem.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
        usage("missing value after " + arg);
      return argv[++i];
    };
    auto number = [&](const std::string& text) {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (end == text.c_str() || *end != '\0' || !std::isfinite(v))
        usage("not a number: '" + text + "' for " + arg);
      return v;
    };
    if (arg == "--family") {
      o.family = value();
    } else if (arg == "--dofs") {
      o.target_dofs = static_cast<long>(number(value()));
    } else if (arg == "--n") {
      o.lattice_n = static_cast<int>(number(value()));
    } else if (arg == "--elements") {
      o.elements_per_member = static_cast<int>(number(value()));
    } else if (arg == "--loops") {
      o.loops = static_cast<int>(number(value()));
    } else if (arg == "--modes") {
      o.modes = static_cast<int>(number(value()));
    } else if (arg == "--shift") {
      o.shift = number(value());
    } else if (arg == "--export") {
      o.export_dir = value();
    } else if (arg == "--breakdown") {
      o.breakdown = true;
    } else if (arg == "--analyze-only") {
      o.analyze_only = true;
    } else if (arg == "--help" || arg == "-h") {
      usage("help");
    } else {
      usage("unknown argument '" + arg + "'");
    }
  }
  if (o.family != "lattice" && o.family != "loop")
    usage("--family must be lattice or loop");
  if (o.family == "loop" && o.target_dofs <= 0)
    usage("the loop needs --dofs");
  if (o.family == "lattice" && o.target_dofs <= 0 && o.lattice_n < 2)
    usage("the lattice needs --dofs or --n >= 2");
  if (o.elements_per_member < 1)
    usage("--elements must be >= 1");
  if (o.loops < 1)
    usage("--loops must be >= 1");
  if (o.modes < 1)
    usage("--modes must be >= 1");
  return o;
}

struct Materials {
  std::size_t steel, tube, water;
};

Materials add_materials(cmfm::Model& model) {
  Materials m{};
  m.steel = model.add_material(cmfm::Material::from_poisson("stainless", 193e9, 0.3, 8000));
  m.tube = model.add_section(cmfm::Section::circular_tube("tube 6x0.5", 6e-3, 0.5e-3));
  m.water = model.add_fluid({"water", 998.0, 0.0});
  return m;
}

// ---- lattice ------------------------------------------------------------------------------

long lattice_dofs(long n, long e) {
  return 6 * n * n * (n - 1) * (3 * e - 2);
}

int lattice_n_for(long target_dofs, int elements) {
  int best = 2;
  for (int n = 2; n < 400; ++n) {
    if (std::abs(lattice_dofs(n, elements) - target_dofs) <
        std::abs(lattice_dofs(best, elements) - target_dofs))
      best = n;
  }
  return best;
}

struct Description {
  std::string text;  // JSON fields describing the geometry, without braces
  std::size_t elements = 0;
};

Description build_lattice(cmfm::Model& model, int n, int e) {
  const Materials mat = add_materials(model);
  const cmfm::Vector3 spacing(0.100, 0.113, 0.127);
  auto lattice_index = [n](int i, int j, int k) { return (static_cast<std::size_t>(k) * n + j) * n + i; };
  std::vector<std::size_t> lattice(static_cast<std::size_t>(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const std::size_t id =
            model.add_node("n" + std::to_string(model.nodes().size()),
                           cmfm::Vector3(i * spacing.x(), j * spacing.y(), k * spacing.z()));
        lattice[lattice_index(i, j, k)] = id;
        if (k == 0)
          model.fix(id);  // the bottom face is clamped
      }
  // A member from lattice node a to b in E elements; the orientation (local y) is z for the
  // members along x and y and x for the members along z: never parallel to the member.
  std::size_t elements = 0;
  auto member = [&](std::size_t a, std::size_t b, const cmfm::Vector3& orientation) {
    const cmfm::Vector3 pa = model.nodes()[a].position, pb = model.nodes()[b].position;
    std::size_t previous = a;
    for (int s = 1; s <= e; ++s) {
      std::size_t next = b;
      if (s < e)
        next = model.add_node("n" + std::to_string(model.nodes().size()), pa + (pb - pa) * (double(s) / e));
      model.add_tube({"t" + std::to_string(elements++), {previous, next}, mat.tube, mat.steel, orientation},
                     mat.water);
      previous = next;
    }
  };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const std::size_t here = lattice[lattice_index(i, j, k)];
        if (i + 1 < n)
          member(here, lattice[lattice_index(i + 1, j, k)], cmfm::Vector3::UnitZ());
        if (j + 1 < n)
          member(here, lattice[lattice_index(i, j + 1, k)], cmfm::Vector3::UnitZ());
        if (k + 1 < n)
          member(here, lattice[lattice_index(i, j, k + 1)], cmfm::Vector3::UnitX());
      }
  std::ostringstream out;
  out << "\"n\":" << n << ",\"elements_per_member\":" << e << ",\"spacing_m\":[" << spacing.x() << ','
      << spacing.y() << ',' << spacing.z() << "]";
  return {out.str(), elements};
}

// ---- loop ---------------------------------------------------------------------------------

// The window centre line: left foot (-w/2, 0, 0) up to z = h, across the top, down to the right
// foot; the two top corners are quarter circles of radius r. Straight parts and arcs are split
// into elements of (nearly) the same length so that the mesh is uniform.
double add_window(cmfm::Model& model, const Materials& mat, long target_dofs, double y, double height,
                  const std::string& prefix, std::size_t& elements) {
  const double width = 0.25, radius = 0.03;
  const double leg = height - radius, top = width - 2 * radius, arc = 0.5 * M_PI * radius;
  const double total = 2 * leg + top + 2 * arc;
  const long wanted_elements = std::max<long>(8, target_dofs / 6 + 1);
  const double h = total / static_cast<double>(wanted_elements);
  const int n_leg = std::max(1, static_cast<int>(std::lround(leg / h)));
  const int n_top = std::max(1, static_cast<int>(std::lround(top / h)));
  const int n_arc = std::max(2, static_cast<int>(std::lround(arc / h)));

  std::vector<cmfm::Vector3> points;
  const cmfm::Vector3 left_foot(-width / 2, y, 0), right_foot(width / 2, y, 0);
  const cmfm::Vector3 left_tangent(-width / 2, y, leg), right_tangent(width / 2, y, leg);
  const cmfm::Vector3 left_centre(-width / 2 + radius, y, leg), right_centre(width / 2 - radius, y, leg);
  for (int i = 0; i < n_leg; ++i)
    points.push_back(left_foot + (left_tangent - left_foot) * (double(i) / n_leg));
  for (int i = 0; i < n_arc; ++i) {  // from pointing -x (angle pi) to pointing +z (angle pi/2)
    const double angle = M_PI - 0.5 * M_PI * i / n_arc;
    points.push_back(left_centre + radius * cmfm::Vector3(std::cos(angle), 0, std::sin(angle)));
  }
  const cmfm::Vector3 top_left(-width / 2 + radius, y, height), top_right(width / 2 - radius, y, height);
  for (int i = 0; i < n_top; ++i)
    points.push_back(top_left + (top_right - top_left) * (double(i) / n_top));
  for (int i = 0; i < n_arc; ++i) {  // from +z (pi/2) to +x (0)
    const double angle = 0.5 * M_PI - 0.5 * M_PI * i / n_arc;
    points.push_back(right_centre + radius * cmfm::Vector3(std::cos(angle), 0, std::sin(angle)));
  }
  for (int i = 0; i <= n_leg; ++i)
    points.push_back(right_tangent + (right_foot - right_tangent) * (double(i) / n_leg));

  std::vector<std::size_t> nodes;
  nodes.reserve(points.size());
  for (const auto& p : points)
    nodes.push_back(model.add_node(prefix + "p" + std::to_string(nodes.size()), p));
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    // The orientation vector is normal to the window plane (y), never parallel to an element.
    model.add_tube({prefix + "t" + std::to_string(i),
                    {nodes[i], nodes[i + 1]},
                    mat.tube,
                    mat.steel,
                    cmfm::Vector3::UnitY()},
                   mat.water);
  }
  elements += nodes.size() - 1;
  model.attach_to_casing(nodes.front());
  model.attach_to_casing(nodes.back());
  return total / static_cast<double>(nodes.size() - 1);
}

Description build_loop(cmfm::Model& model, long target_dofs, int loops) {
  const Materials mat = add_materials(model);
  std::size_t elements = 0;
  double element_length = 0;
  for (int k = 0; k < loops; ++k) {
    const std::string prefix = loops > 1 ? "w" + std::to_string(k) + "." : "";
    element_length =
        add_window(model, mat, target_dofs / loops, 0.05 * k, 0.20 * (1 + 0.013 * k), prefix, elements);
  }
  std::ostringstream out;
  out.precision(6);
  out << "\"loops\":" << loops << ",\"width_m\":0.25,\"height_m\":0.2,\"corner_radius_m\":0.03"
      << ",\"element_length_m\":" << element_length;
  return {out.str(), elements};
}

// ---- breakdown ----------------------------------------------------------------------------

const char* ordering_name(int method) {
  switch (method) {
    case CHOLMOD_NATURAL:
      return "natural";
    case CHOLMOD_GIVEN:
      return "given";
    case CHOLMOD_AMD:
      return "AMD";
    case CHOLMOD_METIS:
      return "METIS";
    case CHOLMOD_NESDIS:
      return "NESDIS";
    case CHOLMOD_COLAMD:
      return "COLAMD";
    case CHOLMOD_POSTORDERED:
      return "postordered";
    default:
      return "?";
  }
}

// CHOLMOD's symbolic analysis of `shifted` as JSON fields: time, chosen ordering, nnz(L), flops.
std::string analyze(Eigen::CholmodDecomposition<cmfm::SparseMatrix, Eigen::Lower>& cholesky,
                    const cmfm::SparseMatrix& shifted) {
  std::ostringstream out;
  out.precision(6);
  const auto t = Clock::now();
  cholesky.analyzePattern(shifted);
  out << "\"cholmod_analyze_s\":" << seconds_since(t);
  const cholmod_common& c = cholesky.cholmod();
  const int selected =
      c.selected >= 0 && c.selected < CHOLMOD_MAXMETHODS ? c.method[c.selected].ordering : -1;
  out << ",\"cholmod_ordering\":\"" << ordering_name(selected) << "\",\"cholmod_lnz\":" << c.lnz
      << ",\"cholmod_flops\":" << c.fl;
  for (int m = 0; m < CHOLMOD_MAXMETHODS; ++m) {  // every ordering CHOLMOD tried
    if (!(c.method[m].lnz > 0))
      continue;
    out << ",\"cholmod_tried_" << ordering_name(c.method[m].ordering) << "_lnz\":" << c.method[m].lnz;
  }
  return out.str();
}

// Times the pieces of assemble() and undamped_modes() that can be reproduced through the public
// API and CHOLMOD itself (the same calls as src/modal/undamped_modes.cpp: an Eigen
// CholmodDecomposition<SparseMatrix, Lower> in its default, automatic mode).
std::string breakdown(const cmfm::Model& model, const cmfm::System& system, const cmfm::ModalBasis& modes,
                      double shift) {
  std::ostringstream out;
  out.precision(6);
  {
    const auto t = Clock::now();
    const cmfm::DofMap dofs(model);
    out << "\"dofmap_s\":" << seconds_since(t);
  }
  {
    cmfm::AssemblyOptions conventional;
    conventional.fluid_forces = cmfm::FluidForceModel::conventional;
    const auto t = Clock::now();
    const cmfm::System s = cmfm::assemble(model, conventional);
    out << ",\"assembly_conventional_s\":" << seconds_since(t);
  }
  const cmfm::SparseMatrix& k = system.stiffness.free;
  const cmfm::SparseMatrix& m = system.mass.free;
  auto t = Clock::now();
  const cmfm::SparseMatrix shifted = k - shift * m;
  out << ",\"shifted_matrix_s\":" << seconds_since(t);
  Eigen::CholmodDecomposition<cmfm::SparseMatrix, Eigen::Lower> cholesky;
  out << "," << analyze(cholesky, shifted);
  const cholmod_common& c = cholesky.cholmod();
  t = Clock::now();
  cholesky.factorize(shifted);
  // CHOLMOD_AUTO (Eigen's default) goes supernodal when flops / nnz(L) >= supernodal_switch.
  out << ",\"cholmod_factorize_s\":" << seconds_since(t)
      << ",\"cholmod_supernodal\":" << (c.lnz > 0 && c.fl / c.lnz >= c.supernodal_switch ? "true" : "false");
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::VectorXd x(k.rows());
  for (long i = 0; i < x.size(); ++i)
    x[i] = uniform(random);
  const int repeats = 5;
  Eigen::VectorXd y;
  t = Clock::now();
  for (int r = 0; r < repeats; ++r)
    y = cholesky.solve(x);
  const double solve = seconds_since(t) / repeats;
  t = Clock::now();
  for (int r = 0; r < repeats; ++r)
    y = m * x;
  const double product = seconds_since(t) / repeats;
  out << ",\"cholmod_solve_s\":" << solve << ",\"mass_product_s\":" << product
      << ",\"lanczos_operations\":" << modes.operations << ",\"lanczos_restarts\":" << modes.iterations
      << ",\"solves_total_s\":" << solve * modes.operations;
  return out.str();
}

}  // namespace

int main(int argc, char** argv) try {
  const Options options = parse(argc, argv);

  const double cpu_start = cpu_seconds();
  auto start = Clock::now();
  cmfm::Model model;
  Description description;
  if (options.family == "lattice") {
    const int n = options.lattice_n >= 2 ? options.lattice_n
                                         : lattice_n_for(options.target_dofs, options.elements_per_member);
    description = build_lattice(model, n, options.elements_per_member);
  } else {
    description = build_loop(model, options.target_dofs, options.loops);
  }
  const double build_s = seconds_since(start);
  const double rss_build = peak_rss_mb();

  if (options.analyze_only) {
    cmfm::AssemblyOptions conventional;
    conventional.fluid_forces = cmfm::FluidForceModel::conventional;
    start = Clock::now();
    const cmfm::System system = cmfm::assemble(model, conventional);
    const double assembly_s = seconds_since(start);
    const cmfm::SparseMatrix shifted = system.stiffness.free - options.shift * system.mass.free;
    Eigen::CholmodDecomposition<cmfm::SparseMatrix, Eigen::Lower> cholesky;
    const std::string analysis = analyze(cholesky, shifted);
    std::printf(
        "{\"tool\":\"cmfm\",\"family\":\"%s\",%s,\"dofs\":%zu,\"nnz\":%ld,\"build_s\":%g,"
        "\"assembly_conventional_s\":%g,%s,\"peak_rss_mb\":%g}\n",
        options.family.c_str(), description.text.c_str(), system.size(),
        static_cast<long>(system.stiffness.free.nonZeros()), build_s, assembly_s, analysis.c_str(),
        peak_rss_mb());
    return 0;
  }

  start = Clock::now();
  const double cpu_build = cpu_seconds();
  const cmfm::System system = cmfm::assemble(model);
  const double assembly_s = seconds_since(start);
  const double rss_assembly = peak_rss_mb();
  const double cpu_assembly = cpu_seconds();

  cmfm::ModalOptions modal;
  modal.count = options.modes;
  modal.shift = options.shift;
  start = Clock::now();
  const cmfm::ModalBasis modes = cmfm::undamped_modes(system, modal);
  const double modes_s = seconds_since(start);
  const double rss_modes = peak_rss_mb();
  const double cpu_modes = cpu_seconds();

  double export_s = -1;
  if (!options.export_dir.empty()) {
    start = Clock::now();
    cmfm::export_matrix_market(system, options.export_dir);
    export_s = seconds_since(start);
  }
  std::string details;
  if (options.breakdown)
    details = breakdown(model, system, modes, options.shift);

  std::ostringstream out;
  out.precision(6);
  out << "{\"tool\":\"cmfm\",\"family\":\"" << options.family << "\"," << description.text
      << ",\"nodes\":" << model.nodes().size() << ",\"elements\":" << description.elements
      << ",\"dofs\":" << system.size() << ",\"nnz\":" << system.stiffness.free.nonZeros()
      << ",\"modes\":" << modes.count() << ",\"shift\":" << options.shift << ",\"build_s\":" << build_s
      << ",\"assembly_s\":" << assembly_s << ",\"modes_s\":" << modes_s
      << ",\"build_cpu_s\":" << cpu_build - cpu_start << ",\"assembly_cpu_s\":" << cpu_assembly - cpu_build
      << ",\"modes_cpu_s\":" << cpu_modes - cpu_assembly << ",\"rss_after_build_mb\":" << rss_build
      << ",\"rss_after_assembly_mb\":" << rss_assembly << ",\"peak_rss_mb\":" << rss_modes
      << ",\"lanczos_restarts\":" << modes.iterations << ",\"lanczos_operations\":" << modes.operations;
  if (export_s >= 0)
    out << ",\"export_s\":" << export_s << ",\"export_dir\":\"" << options.export_dir << "\"";
  if (!details.empty())
    out << "," << details;
  out << ",\"frequencies_hz\":[";
  char buffer[32];
  for (int i = 0; i < modes.count(); ++i) {
    std::snprintf(buffer, sizeof buffer, "%.17g", modes.frequency_hz(i));
    out << (i ? "," : "") << buffer;
  }
  out << "]}";
  std::printf("%s\n", out.str().c_str());
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "cmfm_bench: %s\n", error.what());
  return 1;
}
