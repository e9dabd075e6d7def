// YAML model files: schema checks with "did you mean", parameters and expressions (muparser),
// includes, reading tube paths into TubeRuns (built by add_tube_path), and the mapping of library
// errors back to file:line:column.
#include "cmfm/io/model_file.hpp"

#include <muParser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <tuple>

#include "../format.hpp"
#include "../input_file.hpp"
#include "../suggestion.hpp"
#include "cmfm/model/tube_builder.hpp"
#include "cmfm/model/tube_path.hpp"
#include "yaml_reader.hpp"

namespace cmfm {

SourceLocation ModelFile::location_of(const Entity& entity) const {
  const auto it = locations.find({entity.kind, entity.name});
  if (it != locations.end())
    return it->second;
  return {files.empty() ? std::string() : files.front(), 1, 1};
}

SourceLocation ModelFile::location_of_node(const std::string& node) const {
  return location_of({Entity::Kind::node, node});
}

namespace {

using detail::join;
using detail::suggestion;

constexpr int kFormatVersion = 1;

// Points of one tube path: real meters have a few dozen corners; the self-intersection check is
// quadratic in them, and with the element limit this bounds it to kMaxPathPoints * max_elements
// segment pairs over the whole model.
constexpr std::size_t kMaxPathPoints = 1000;
// Named points of one tube: an 'at' point is found by a search over all of the tube's nodes, so
// the work is their product (1e5 points on a tube of 2e5 elements took minutes). Sensors and
// actuators need a handful.
constexpr std::size_t kMaxNamedPoints = 1000;

using detail::Located;

class Loader : private detail::YamlReader {
 public:
  Loader(const LoadOptions& options)
      : detail::YamlReader(result_.parameters, "docs/model-format.md"), options_(options) {}

  ModelFile load(const std::string& text, const std::string& file);

 private:
  void warn(const Located& value, const std::string& message) { warn(where(value), message); }
  // Records where a part of the model is defined, for ModelFile::location_of.
  void defined(Entity::Kind kind, const std::string& name, const Located& definition) {
    result_.locations[{kind, name}] = where(definition);
  }
  void warn(const SourceLocation& location, const std::string& message) {
    if (options_.strict)
      throw InputFileError(location, message + " (an error with --strict)",
                           "check the value and its unit (SI: metres, pascals, kilograms)");
    result_.warnings.push_back({location, message});
  }

  // ---- documents and includes --------------------------------------------------------------
  void read_document(const std::string& source, const std::string& file, std::vector<std::string>& stack);
  void check_include_depth(const Located& item, const std::string& relative, std::size_t depth) const;
  struct AliasCount;
  double expanded_size(const Located& value, const Located& blame, AliasCount& count) const;
  std::string read_included_file(const Located& item, const std::string& path);
  YAML::Node parse(const std::string& text, const std::string& file) const;

  // ---- building ----------------------------------------------------------------------------
  void build_parameters();
  void build_materials();
  void build_sections();
  void build_fluids();
  void build_nodes();
  void build_elements();
  void build_tubes();
  void check_flow_continuity();
  void build_rigid_bodies();
  void build_bushings();
  void build_rigid_links();
  void build_supports();
  void build_casing();
  void build_transducers();
  void build_damping_and_operating_point();
  void build_drive();
  std::size_t node_at(const Located& value, const std::string& what);
  // The optional 'theory' and 'rotary_inertia' keys of an element or a tube.
  void read_beam_theory(const Located& value, const std::string& what, BeamTheory& theory,
                        bool& rotary_inertia) const {
    if (has(value, "theory")) {
      const std::string name = text(child(value, "theory"), what + " theory");
      if (name == "timoshenko")
        theory = BeamTheory::timoshenko;
      else if (name != "euler_bernoulli")
        fail(child(value, "theory"), what + ": unknown theory '" + name + "'",
             "use euler_bernoulli or timoshenko");
    }
    if (has(value, "rotary_inertia")) {
      try {
        rotary_inertia = child(value, "rotary_inertia").node.as<bool>();
      } catch (const YAML::Exception&) {
        fail(child(value, "rotary_inertia"), what + " rotary_inertia must be true or false",
             "write true or false");
      }
    }
  }
  Attachment attachment(const Located& value, const std::string& what);
  std::size_t element_count() const;
  void check_element_budget(const Located& key, const std::string& what, double added) const;
  void check_tube_size(const Located& key, const Located& value, const TubePath& path,
                       double polyline_length) const;
  void add_node(const std::string& name, const Vector3& position, const Located& where_defined);
  void plausibility_of_section(const Located& value, const Section& section);

  // Entries of the top-level section `key` from every file, in order: (name, value, key node).
  std::vector<std::pair<Located, Located>> entries(const std::string& key) const;

  const LoadOptions& options_;
  ModelFile result_;
  std::vector<Located> documents_;
  std::set<std::string> included_;
  std::size_t bytes_read_ = 0;  // of the model file and its includes, against options_.max_file_size
  std::map<std::string, std::size_t> materials_, sections_, fluids_, nodes_;
};

const std::vector<std::string> kTopLevelKeys = {
    "cmfm_model",      "include",     "parameters",   "materials", "sections", "fluids",
    "operating_point", "casing",      "nodes",        "elements",  "tubes",    "rigid_bodies",
    "bushings",        "rigid_links", "supports",     "actuators", "sensors",  "inputs",
    "outputs",         "damping",     "fluid_forces", "drive"};

using detail::position_in;

// Two checks yaml-cpp does not make: the text must be UTF-8, and a quoted scalar must be closed
// (yaml-cpp 0.7 lets an unterminated quote swallow the rest of the file).
void check_utf8_and_quotes(const std::string& text, const std::string& file) {
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const int length = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool valid = length > 0 && i + static_cast<std::size_t>(length) <= text.size();
    for (int k = 1; valid && k < length; ++k)
      valid = (static_cast<unsigned char>(text[i + static_cast<std::size_t>(k)]) >> 6) == 0x2;
    if (!valid) {
      throw InputFileError(position_in(text, i, file),
                           "the file is not UTF-8 text (byte " + std::to_string(c) + ")",
                           "save the file as UTF-8");
    }
    i += static_cast<std::size_t>(length);
  }
  char quote = 0;
  std::size_t opened = 0;
  char previous = '\n';  // last non-blank character outside a quote
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote == '"') {
      if (c == '\\')
        ++i;
      else if (c == '"')
        quote = 0;
      continue;
    }
    if (quote == '\'') {
      if (c == '\'' && i + 1 < text.size() && text[i + 1] == '\'')
        ++i;
      else if (c == '\'')
        quote = 0;
      continue;
    }
    if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '\n')) {
      while (i < text.size() && text[i] != '\n')
        ++i;
      previous = '\n';
      continue;
    }
    // A quote starts a scalar only where a scalar can start.
    if ((c == '"' || c == '\'') && std::string(":,[{-\n?").find(previous) != std::string::npos) {
      quote = c;
      opened = i;
      continue;
    }
    if (c != ' ' && c != '\t' && c != '\r')
      previous = c;
  }
  if (quote) {
    throw InputFileError(position_in(text, opened, file),
                         std::string("YAML syntax error: the ") + (quote == '"' ? "double" : "single") +
                             " quote opened here is never closed",
                         "close the quoted text on the same line");
  }
}

YAML::Node Loader::parse(const std::string& source, const std::string& file) const {
  const std::string text = detail::with_newlines(source);
  // Binary garbage: a NUL byte or another control character cannot be in a YAML text.
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == 0 || (c < 0x20 && c != '\n' && c != '\t')) {
      throw InputFileError(position_in(text, i, file),
                           "the file contains a binary control character (byte " + std::to_string(c) + ")",
                           "give a YAML text file (UTF-8)");
    }
  }
  check_utf8_and_quotes(text, file);
  return detail::load_one_document(text, file, "start it with 'cmfm_model: 1' (see docs/model-format.md)");
}

// The model file or an include, placed at `from` (the include's line, or path:1:1) when refused.
std::string read_file(const std::string& path, const SourceLocation& from, std::size_t max_size) {
  try {
    return detail::read_input_file(path, max_size, "the model file '" + path + "'");
  } catch (const IoError& error) {
    throw IoError(from.str(), error.problem(), error.fix());
  } catch (const InputError& error) {
    throw InputFileError(from, error.problem(), error.fix());
  }
}

// YAML aliases (*name) share the anchored node, so yaml-cpp's tree stays small, but the loader
// visits a shared node once for every use: aliases of aliases grow the work exponentially (ten
// levels of ten aliases are 10^10 visits). The nodes that all aliases of a file bring in are
// counted before the file is used and limited to this, a hundred times what a hand-written model
// could share sensibly; an alias inside the node it names (&a [*a]) makes a cycle and is refused.
constexpr double kMaxAliasedNodes = 1e5;

// Memo of expanded_size by node. yaml-cpp gives a node no public identity, so a node is named by its
// mark and type (a block mapping has the mark of its first key, a scalar of another type); an alias
// shares the mark of its anchor.
struct Loader::AliasCount {
  using Key = std::tuple<int, int, int>;
  static Key key_of(const YAML::Node& node) {
    return {node.Mark().line, node.Mark().column, static_cast<int>(node.Type())};
  }
  std::map<Key, double> size;  // expanded node count of each node seen
  std::set<Key> open;          // the nodes being counted (their ancestors): met again, a cycle
  double brought_in = 0;       // nodes that aliases repeat
};

// The number of nodes in `value` with every alias expanded. `blame` is the nearest place that
// belongs to the use rather than to the anchor (the key of a mapping entry, else the enclosing
// collection): refusals are reported there, at the alias's line.
double Loader::expanded_size(const Located& value, const Located& blame, AliasCount& count) const {
  const AliasCount::Key key = AliasCount::key_of(value.node);
  if (count.open.count(key)) {
    fail(blame, "a YAML alias here refers to the node that contains it (a cycle)",
         "remove the alias (*name) or point it to a node outside the anchored one (&name)");
  }
  if (const auto it = count.size.find(key); it != count.size.end()) {
    count.brought_in += it->second;
    if (count.brought_in > kMaxAliasedNodes) {
      fail(blame,
           "YAML aliases (*name) up to here repeat more than " + detail::format_number(kMaxAliasedNodes, 3) +
               " YAML nodes",
           "write the repeated parts out, or use parameters and includes instead of many aliases");
    }
    return it->second;
  }
  count.open.insert(key);
  double size = 1;
  if (value.node.IsMap()) {
    for (const auto& entry : value.node) {
      const Located entry_key{entry.first, value.file};
      size += expanded_size(entry_key, entry_key, count) +
              expanded_size({entry.second, value.file}, entry_key, count);
    }
  } else if (value.node.IsSequence()) {
    for (const auto& item : value.node)
      size += expanded_size({item, value.file}, blame, count);
  }
  count.open.erase(key);
  count.size.emplace(key, size);
  return size;
}

// Includes nest at most this deep (the model file is level 1): each level is a recursion of
// read_document with its YAML tree, and a chain some thousands deep overflowed the stack. Real
// models nest two or three levels.
constexpr std::size_t kMaxIncludeDepth = 32;

void Loader::check_include_depth(const Located& item, const std::string& relative, std::size_t depth) const {
  if (depth >= kMaxIncludeDepth) {
    fail(item,
         "including '" + relative + "' nests includes more than " + std::to_string(kMaxIncludeDepth) +
             " levels deep",
         "include the files side by side from one file (include: [a.yaml, b.yaml]) instead of in a chain");
  }
}

// An include, read within what is left of the size limit, which holds for the model file and all
// its includes together (else many files, each below the limit, add up without bound).
std::string Loader::read_included_file(const Located& item, const std::string& path) {
  std::string text = read_file(path, where(item), options_.max_file_size);
  bytes_read_ += text.size();
  if (bytes_read_ > options_.max_file_size) {
    fail(item,
         "with '" + path + "' the model file and its includes are " + std::to_string(bytes_read_) +
             " bytes, more than the limit of " + std::to_string(options_.max_file_size) + " bytes",
         "a model file describes geometry, not meshes: use tube paths with max_element_length");
  }
  return text;
}

void Loader::read_document(const std::string& source, const std::string& file,
                           std::vector<std::string>& stack) {
  const YAML::Node root = parse(source, file);
  const Located doc{root, file};
  if (!root.IsMap())
    fail(doc, "the top level of a model file must be a mapping", "start the file with 'cmfm_model: 1'");
  AliasCount alias_count;
  expanded_size(doc, doc, alias_count);
  check_keys(doc, "the model file", kTopLevelKeys, {"cmfm_model"});
  const Located version = child(doc, "cmfm_model");
  if (number(version, "cmfm_model (the format version)") != kFormatVersion) {
    fail(version, "format version " + version.node.Scalar() + " is not supported",
         "this cmfm reads 'cmfm_model: 1'");
  }
  stack.push_back(std::filesystem::weakly_canonical(file).string());
  result_.files.push_back(file);
  if (has(doc, "include")) {
    const Located includes = child(doc, "include");
    const auto base = std::filesystem::path(file).parent_path();
    auto include_one = [&](const Located& item) {
      const std::string relative = text(item, "an include");
      const std::string path = (base / relative).string();
      std::string canonical;
      try {
        canonical = std::filesystem::weakly_canonical(path).string();
      } catch (const std::filesystem::filesystem_error& error) {
        // A name too long for the system (ENAMETOOLONG) or a path that cannot be followed: bad
        // input at the include, not an internal error.
        fail(item, "the include '" + relative + "' cannot be resolved: " + error.code().message(),
             "give the path of an existing model file");
      }
      if (std::find(stack.begin(), stack.end(), canonical) != stack.end()) {
        fail(item, "including '" + relative + "' makes a loop of includes",
             "remove the include that leads back to this file");
      }
      if (!included_.insert(canonical).second)
        return;  // each file is read once (diamond includes)
      check_include_depth(item, relative, stack.size());
      read_document(read_included_file(item, path), path, stack);
    };
    if (includes.node.IsSequence()) {
      for (const auto& item : includes.node)
        include_one({item, file});
    } else {
      include_one(includes);
    }
  }
  stack.pop_back();
  documents_.push_back(doc);  // after its includes: included definitions come first
}

std::vector<std::pair<Located, Located>> Loader::entries(const std::string& key) const {
  std::vector<std::pair<Located, Located>> out;
  std::map<std::string, Located> seen;
  for (const Located& doc : documents_) {
    if (!has(doc, key))
      continue;
    const Located section = child(doc, key);
    require_map(section, "'" + key + "'");
    for (const auto& entry : section.node) {
      const Located name{entry.first, doc.file};
      const std::string n = text(name, "a name in '" + key + "'");
      if (const auto it = seen.find(n); it != seen.end()) {
        fail(name, "'" + n + "' is defined twice in '" + key + "' (first at " + where(it->second).str() + ")",
             "give every entry a unique name");
      }
      seen.emplace(n, name);
      out.push_back({name, {entry.second, doc.file}});
    }
  }
  return out;
}

void Loader::build_parameters() {
  for (const auto& entry : entries("parameters")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    if (name.empty() || !(std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_') ||
        !std::all_of(name.begin(), name.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; })) {
      fail(key, "'" + name + "' is not a valid parameter name",
           "use letters, digits and _, starting with a letter or _");
    }
    if (name == "pi")
      fail(key, "'pi' is a built-in constant and cannot be a parameter", "choose another name");
    const auto override_value = options_.parameter_overrides.find(name);
    const auto override_expression = options_.parameter_expressions.find(name);
    if (override_value != options_.parameter_overrides.end()) {
      result_.parameters[name] = override_value->second;
    } else if (override_expression != options_.parameter_expressions.end()) {
      const std::string option = "--set " + name + "=" + override_expression->second;
      try {
        result_.parameters[name] = evaluate(override_expression->second, "parameter '" + name + "'");
      } catch (const InputError& error) {
        throw InputError(option, error.problem(),
                         error.fix() + " (a --set value may use the parameters defined above '" + name +
                             "' in the file, as the file's own expression would)");
      }
    } else {
      result_.parameters[name] = number(value, "parameter '" + name + "'");
    }
  }
  std::vector<std::string> overridden;
  for (const auto& entry : options_.parameter_overrides)
    overridden.push_back(entry.first);
  for (const auto& entry : options_.parameter_expressions)
    overridden.push_back(entry.first);
  for (const std::string& name : overridden) {
    if (!result_.parameters.count(name)) {
      std::vector<std::string> names;
      for (const auto& entry : result_.parameters)
        names.push_back(entry.first);
      const std::string guess = suggestion(name, names);
      // A command-line error, not the file's: named by its option, with no file position.
      throw InputError("--set " + name, "the model has no parameter '" + name + "'",
                       guess.empty() ? "parameters: " + join(names) : "did you mean '" + guess + "'?");
    }
  }
}

void Loader::build_materials() {
  for (const auto& entry : entries("materials")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "material '" + name + "'";
    check_keys(value, what, {"E", "nu", "G", "density"}, {"E", "density"});
    const double e = positive(child(value, "E"), what + " E");
    const double density = positive(child(value, "density"), what + " density", true);
    Material material;
    if (has(value, "G") == has(value, "nu"))
      fail(value, what + " needs exactly one of 'nu' and 'G'",
           "give Poisson's ratio nu (0.3 for steel) or the shear modulus G");
    if (has(value, "nu")) {
      material = at(child(value, "nu"), [&] {
        return Material::from_poisson(name, e, number(child(value, "nu"), what + " nu"), density);
      });
    } else {
      material = {name, e, positive(child(value, "G"), what + " G"), density};
    }
    if (e < 1e8 || e > 2e12)
      warn(child(value, "E"), what + ": E = " + child(value, "E").node.Scalar() +
                                  " Pa is implausible for a structural material (expected 1e8 to 2e12 Pa)");
    if (density > 0 && (density < 100 || density > 25000))
      warn(child(value, "density"), what + ": density " + child(value, "density").node.Scalar() +
                                        " kg/m^3 is implausible for a solid (expected 100 to 25000)");
    materials_[name] = at(key, [&] { return result_.model.add_material(material); });
    defined(Entity::Kind::material, name, key);
  }
}

void Loader::plausibility_of_section(const Located& value, const Section& section) {
  if (section.kind() == Section::Kind::circular_tube && section.outer_diameter() > 0.5) {
    warn(value, "section '" + section.name() + "': an outer diameter of " +
                    std::to_string(section.outer_diameter()) +
                    " m is implausible for a flow-meter tube (was mm meant? the unit is metres)");
  }
  if (section.kind() == Section::Kind::circular_tube && section.bore_area() > 0 &&
      section.wall() > 0.3 * section.outer_diameter()) {
    warn(value, "section '" + section.name() + "': a wall of " + std::to_string(section.wall()) +
                    " m leaves a bore of only " +
                    std::to_string(section.outer_diameter() - 2 * section.wall()) +
                    " m, implausibly thick for a tube");
  }
}

void Loader::build_sections() {
  for (const auto& entry : entries("sections")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "section '" + name + "'";
    check_keys(value, what,
               {"outer_diameter", "wall", "diameter", "area", "Iy", "Iz", "J", "shear_area_y", "shear_area_z",
                "bore_area"});
    Section section;
    if (has(value, "outer_diameter")) {
      check_keys(value, what + " (a circular tube)", {"outer_diameter", "wall"}, {"outer_diameter", "wall"});
      section = at(value, [&] {
        return Section::circular_tube(name,
                                      positive(child(value, "outer_diameter"), what + " outer_diameter"),
                                      positive(child(value, "wall"), what + " wall"));
      });
    } else if (has(value, "diameter")) {
      check_keys(value, what + " (a solid rod)", {"diameter"}, {"diameter"});
      section = at(value, [&] {
        return Section::circular_rod(name, positive(child(value, "diameter"), what + " diameter"));
      });
    } else {
      check_keys(value, what + " (a generic section)",
                 {"area", "Iy", "Iz", "J", "shear_area_y", "shear_area_z", "bore_area"},
                 {"area", "Iy", "Iz", "J"});
      auto optional = [&](const char* k) {
        return has(value, k) ? positive(child(value, k), what + " " + k, true) : 0.0;
      };
      section = at(value, [&] {
        return Section::generic(
            name, positive(child(value, "area"), what + " area"), positive(child(value, "Iy"), what + " Iy"),
            positive(child(value, "Iz"), what + " Iz"), positive(child(value, "J"), what + " J"),
            optional("shear_area_y"), optional("shear_area_z"), optional("bore_area"));
      });
    }
    plausibility_of_section(value, section);
    sections_[name] = at(key, [&] { return result_.model.add_section(section); });
    defined(Entity::Kind::section, name, key);
  }
}

void Loader::build_fluids() {
  for (const auto& entry : entries("fluids")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "fluid '" + name + "'";
    check_keys(value, what, {"density", "pressure"}, {"density"});
    Fluid fluid{name, positive(child(value, "density"), what + " density"),
                has(value, "pressure") ? number(child(value, "pressure"), what + " pressure") : 0.0};
    if (fluid.density > 25000)
      warn(child(value, "density"),
           what + ": density " + child(value, "density").node.Scalar() + " kg/m^3 is implausible");
    fluids_[name] = at(key, [&] { return result_.model.add_fluid(fluid); });
    defined(Entity::Kind::fluid, name, key);
  }
}

void Loader::add_node(const std::string& name, const Vector3& position, const Located& where_defined) {
  nodes_[name] = at(where_defined, [&] { return result_.model.add_node(name, position); });
  defined(Entity::Kind::node, name, where_defined);
}

void Loader::build_nodes() {
  for (const auto& entry : entries("nodes")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    if (nodes_.count(name))
      fail(key, "node '" + name + "' is defined twice", "give every node a unique name");
    add_node(name, vector3(value, "node '" + name + "' position"), key);
  }
}

std::size_t Loader::element_count() const {
  const Model& model = result_.model;
  return model.beams().size() + model.tubes().size() + model.trusses().size();
}

// The model's elements (explicit ones and those of tube paths) must stay within
// options_.max_elements, a limit at which `cmfm check` still ends within 20 s and 3 GiB (see
// docs/model-format.md §17). Refused at the entry's name: for a tube that is a YAML alias (t2: *t1)
// that is the alias's line, the place where the repetition was asked for.
void Loader::check_element_budget(const Located& key, const std::string& what, double added) const {
  const double total = static_cast<double>(element_count()) + added;
  if (total > options_.max_elements) {
    fail(key,
         what + " brings the model to " + detail::format_number(total, 3) +
             " elements, more than the limit of " + detail::format_number(options_.max_elements, 3),
         "use fewer or longer elements (max_element_length); a YAML alias (*name) repeats all of a tube");
  }
}

// Checks made before a tube path is discretised, so that its work stays bounded: the corner count
// (the self-intersection check compares every pair of segments, O(corners^2)), and the element
// count, estimated from the polyline and the bends, within the limit by itself and with the
// elements before it.
void Loader::check_tube_size(const Located& key, const Located& value, const TubePath& path,
                             double polyline_length) const {
  const std::string what = "tube '" + key.node.Scalar() + "'";
  if (path.corners.size() > kMaxPathPoints) {
    fail(child(value, "path"),
         what + " path has " + std::to_string(path.corners.size()) + " points, more than the limit of " +
             std::to_string(kMaxPathPoints),
         "describe the path by its corners and bend radii, not point by point");
  }
  const std::size_t inner = path.corners.size() >= 2 ? path.corners.size() - 2 : 0;
  const double estimate =
      polyline_length / path.max_element_length + static_cast<double>(inner) * path.elements_per_bend;
  if (!(estimate <= options_.max_elements)) {
    fail(child(value, "max_element_length"),
         what + " would have about " + detail::format_number(estimate, 3) + " elements (limit " +
             detail::format_number(options_.max_elements, 3) + ")",
         "choose a larger max_element_length");
  }
  check_element_budget(key, what, estimate);
}

void Loader::build_elements() {
  for (const auto& entry : entries("elements")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "element '" + name + "'";
    check_element_budget(key, what, 1);
    require_map(value, what);
    if (!has(value, "type"))
      fail(value, what + " lacks the key 'type'", "add 'type: beam', 'tube' or 'truss'");
    const std::string type = text(child(value, "type"), what + " type");
    const std::vector<std::string> types{"beam", "tube", "truss"};
    if (std::find(types.begin(), types.end(), type) == types.end()) {
      const std::string guess = suggestion(type, types);
      fail(child(value, "type"), what + ": unknown element type '" + type + "'",
           guess.empty() ? "use beam, tube or truss" : "did you mean '" + guess + "'?");
    }
    if (type == "truss") {
      check_keys(value, what, {"type", "nodes", "section", "material"}, {"nodes", "section", "material"});
    } else {
      check_keys(value, what,
                 {"type", "nodes", "section", "material", "orientation", "theory", "rotary_inertia", "fluid",
                  "flow_fraction"},
                 {"nodes", "section", "material"});
    }
    const Located nodes = child(value, "nodes");
    if (!nodes.node.IsSequence() || nodes.node.size() != 2)
      fail(nodes, what + " nodes must be a list of two node names", "write nodes: [a, b]");
    const std::size_t a = node_at({nodes.node[0], value.file}, what + " node");
    const std::size_t b = node_at({nodes.node[1], value.file}, what + " node");
    const std::size_t section = reference(child(value, "section"), sections_, "section");
    const std::size_t material = reference(child(value, "material"), materials_, "material");
    if (type == "truss") {
      at(key, [&] { return result_.model.add_truss({name, {a, b}, section, material}); });
      defined(Entity::Kind::element, name, key);
      continue;
    }
    Beam beam{name, {a, b}, section, material, Vector3::UnitZ(), BeamTheory::euler_bernoulli, true};
    const Located orientation_node = has(value, "orientation") ? child(value, "orientation") : key;
    if (has(value, "orientation")) {
      beam.orientation = vector3(child(value, "orientation"), what + " orientation");
    } else {
      // Default orientation: global z, or global y for an element along z.
      const Vector3 axis =
          (result_.model.nodes()[b].position - result_.model.nodes()[a].position).normalized();
      beam.orientation = std::abs(axis.z()) > 0.9 ? Vector3::UnitY() : Vector3::UnitZ();
    }
    read_beam_theory(value, what, beam.theory, beam.rotary_inertia);
    if (type == "beam") {
      if (has(value, "fluid") || has(value, "flow_fraction"))
        fail(value, what + ": a beam carries no fluid", "use 'type: tube' for a fluid-conveying element");
      at(orientation_node, [&] { return result_.model.add_beam(beam); });
    } else {
      if (!has(value, "fluid"))
        fail(value, what + " lacks the key 'fluid'", "add 'fluid: NAME' (a tube conveys a fluid)");
      const std::size_t fluid = reference(child(value, "fluid"), fluids_, "fluid");
      const double fraction = has(value, "flow_fraction")
                                  ? positive(child(value, "flow_fraction"), what + " flow_fraction", true)
                                  : 1.0;
      at(orientation_node, [&] { return result_.model.add_tube(beam, fluid, fraction); });
    }
    defined(Entity::Kind::element, name, key);
  }
}

// A `tubes:` entry: read into a TubeRun, built by add_tube_path (cmfm/model/tube_builder.hpp), and the
// library's errors reported where the file says what they are about.
void Loader::build_tubes() {
  for (const auto& entry : entries("tubes")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "tube '" + name + "'";
    check_keys(
        value, what,
        {"section", "material", "fluid", "path", "bend_radius", "max_element_length", "elements_per_bend",
         "orientation", "theory", "rotary_inertia", "flow_fraction", "ends", "points"},
        {"section", "material", "fluid", "path", "max_element_length"});
    TubeRun run;
    run.name = name;
    run.section = reference(child(value, "section"), sections_, "section");
    run.material = reference(child(value, "material"), materials_, "material");
    run.fluid = reference(child(value, "fluid"), fluids_, "fluid");
    TubePath& path = run.path;
    const Located corners = child(value, "path");
    require_sequence(corners, what + " path");
    for (const auto& corner : corners.node)
      path.corners.push_back(vector3({corner, value.file}, what + " path point"));
    const std::size_t inner = path.corners.size() >= 2 ? path.corners.size() - 2 : 0;
    if (has(value, "bend_radius")) {
      const Located radius = child(value, "bend_radius");
      if (radius.node.IsSequence()) {
        if (radius.node.size() != inner)
          fail(radius,
               what + " has " + std::to_string(radius.node.size()) + " bend radii for " +
                   std::to_string(inner) + " corners",
               "give one radius per inner corner, or one for all");
        for (const auto& r : radius.node)
          path.bend_radii.push_back(positive({r, value.file}, what + " bend_radius", true));
      } else {
        path.bend_radii.assign(inner, positive(radius, what + " bend_radius", true));
      }
    } else {
      path.bend_radii.assign(inner, 0.0);
    }
    path.max_element_length = positive(child(value, "max_element_length"), what + " max_element_length");
    if (has(value, "elements_per_bend")) {
      const double count = positive(child(value, "elements_per_bend"), what + " elements_per_bend");
      if (count != std::floor(count))
        fail(child(value, "elements_per_bend"), what + " elements_per_bend must be a whole number",
             "give an integer such as 8");
      if (count > 10000)
        fail(child(value, "elements_per_bend"),
             what + " elements_per_bend is " + child(value, "elements_per_bend").node.Scalar() +
                 ", more than 10000",
             "a bend needs a few dozen elements at most");
      path.elements_per_bend = static_cast<int>(count);
    }
    // Named points: by corner (1-based index of an inner corner), by arc length, or by position.
    std::vector<std::pair<std::string, Located>> by_station;
    std::vector<std::pair<std::string, Located>> by_corner, by_position;
    if (has(value, "points")) {
      const Located points = child(value, "points");
      require_map(points, what + " points");
      if (points.node.size() > kMaxNamedPoints) {
        fail(points,
             what + " has " + std::to_string(points.node.size()) + " named points, more than the limit of " +
                 std::to_string(kMaxNamedPoints),
             "name only the points that sensors, actuators and bushings use");
      }
      for (const auto& entry : points.node) {
        const Located point{entry.second, value.file};
        const std::string point_name = text({entry.first, value.file}, what + " point name");
        check_keys(point, what + " point '" + point_name + "'", {"corner", "arc_length", "at"});
        if (point.node.size() != 1)
          fail(point, what + " point '" + point_name + "' needs exactly one of corner, arc_length, at",
               "give one way to place it");
        if (has(point, "arc_length")) {
          path.stations.push_back(
              positive(child(point, "arc_length"), what + " point '" + point_name + "' arc_length", true));
          by_station.push_back({point_name, point});
        } else if (has(point, "corner")) {
          by_corner.push_back({point_name, point});
        } else {
          by_position.push_back({point_name, point});
        }
      }
    }
    check_tube_size(key, value, path, polyline_length(path));
    const Section& tube_section = result_.model.sections()[run.section];
    if (tube_section.kind() == Section::Kind::circular_tube &&
        path.max_element_length < 0.5 * tube_section.outer_diameter()) {
      warn(child(value, "max_element_length"),
           what + ": elements of at most " + std::to_string(path.max_element_length) +
               " m are shorter than half the tube's diameter; beam theory gains nothing from them and the "
               "stiffness becomes ill-conditioned (the lowest modes drown in round-off)");
    }
    // Ends: casing, fixed, free, or the name of an existing node at the path's end point.
    const Located ends = has(value, "ends") ? child(value, "ends") : key;
    if (has(value, "ends")) {
      check_keys(ends, what + " ends", {"inlet", "outlet"});
      for (const char* side : {"inlet", "outlet"}) {
        if (!has(ends, side))
          continue;
        const Located end_value = child(ends, side);
        const std::string kind = text(end_value, what + " " + side);
        TubeEnd& end = side == std::string("inlet") ? run.inlet : run.outlet;
        if (kind == "casing") {
          end.kind = TubeEnd::Kind::casing;
        } else if (kind == "fixed") {
          end.kind = TubeEnd::Kind::fixed;
        } else if (kind != "free") {
          end.kind = TubeEnd::Kind::node;
          end.node = node_at(end_value, what + " " + side);
        }
      }
    }
    const Located orientation = has(value, "orientation") ? child(value, "orientation") : key;
    if (has(value, "orientation"))
      run.orientation = vector3(orientation, what + " orientation");
    read_beam_theory(value, what, run.theory, run.rotary_inertia);
    if (has(value, "flow_fraction"))
      run.flow_fraction = positive(child(value, "flow_fraction"), what + " flow_fraction", true);

    TubeRunMesh mesh;
    try {
      mesh = add_tube_path(result_.model, run);
    } catch (const TubePathError& error) {
      fail(Located{corners.node[error.point()], value.file}, error);
    } catch (const TubeStationError& error) {
      const auto& [point_name, point] = by_station[error.station()];
      fail(child(point, "arc_length"),
           what + " point '" + point_name + "' at arc length " +
               std::to_string(path.stations[error.station()]) + " m lies outside the path (length " +
               std::to_string(error.path_length()) + " m)",
           "give an arc length between 0 and the path length");
    } catch (const TubeRunError& error) {
      switch (error.part()) {
        case TubeRunError::Part::inlet:
          fail(child(ends, "inlet"), error);
        case TubeRunError::Part::outlet:
          fail(child(ends, "outlet"), error);
        case TubeRunError::Part::node:
          fail(key, error);
        case TubeRunError::Part::element:  // at its orientation when given (the usual cause), else the name
          fail(orientation, error);
      }
    } catch (const InputError& error) {
      fail(corners, error);  // the path as a whole (too few points, too many elements, ...)
    }
    // The elements and the nodes the tube made (not the existing nodes its ends joined) are
    // defined at its name.
    for (const std::size_t tube : mesh.tubes)
      defined(Entity::Kind::element, result_.model.tubes()[tube].beam.name, key);
    for (std::size_t i = 0; i < mesh.nodes.size(); ++i) {
      const bool joined = (i == 0 && run.inlet.kind == TubeEnd::Kind::node) ||
                          (i + 1 == mesh.nodes.size() && run.outlet.kind == TubeEnd::Kind::node);
      if (!joined) {
        const std::string& node_name = result_.model.nodes()[mesh.nodes[i]].name;
        nodes_[node_name] = mesh.nodes[i];
        defined(Entity::Kind::node, node_name, key);
      }
    }
    // The real count: stations and rounding up per piece add to the estimate checked before.
    check_element_budget(key, what, 0);

    // Named points.
    for (std::size_t s = 0; s < by_station.size(); ++s)
      result_.named_points[name + "." + by_station[s].first] = mesh.station_node(s);
    for (const auto& [point_name, point] : by_corner) {
      const Located corner = child(point, "corner");
      const double index = number(corner, what + " point '" + point_name + "' corner");
      if (index != std::floor(index) || index < 1 || index > static_cast<double>(inner)) {
        fail(corner, what + " point '" + point_name + "': corner " + corner.node.Scalar() + " does not exist",
             "give an inner corner's number from 1 to " + std::to_string(inner));
      }
      result_.named_points[name + "." + point_name] = mesh.corner_node(static_cast<std::size_t>(index) - 1);
    }
    for (const auto& [point_name, point] : by_position) {
      const Vector3 target = vector3(child(point, "at"), what + " point '" + point_name + "' at");
      const std::size_t best = nearest_point(mesh.path, target);
      const double miss = (mesh.path.points[best] - target).norm();
      if (miss > path.max_element_length) {
        fail(child(point, "at"),
             what + " point '" + point_name + "' is " + detail::format_number(miss) + " m away from the tube",
             "give a point on the tube's centre line, or use arc_length");
      }
      // Snapping moves the point; say so when it moves by more than round-off, since a sensor or
      // an actuator placed there then acts elsewhere than the file says.
      if (miss > 1e-9 * std::max(1.0, target.norm())) {
        warn(child(point, "at"), what + " point '" + point_name + "' snapped " + detail::format_number(miss) +
                                     " m to node '" + name + "." + std::to_string(best) +
                                     "'; use arc_length to place a node exactly there");
      }
      result_.named_points[name + "." + point_name] = mesh.nodes[best];
    }
  }
}

// Conservation of mass in steady flow: at a node where tube ends meet, the flow fractions that
// arrive must add up to those that leave, and the open inlets (nodes that only feed tubes) must
// together take the meter's whole flow, as must the open outlets. Tolerance 1e-6 on fractions of
// order 1: fractions typed with six digits (0.333333) or as expressions (1/3) pass, a doubled or
// forgotten tube is off by a tenth or more.
void Loader::check_flow_continuity() {
  constexpr double kTolerance = 1e-6;
  std::map<std::size_t, double> arriving, leaving;  // by node index: the warnings in a stable order
  bool flowing = false;
  for (const Tube& tube : result_.model.tubes()) {
    leaving[tube.beam.nodes[0]] += tube.flow_fraction;
    arriving[tube.beam.nodes[1]] += tube.flow_fraction;
    flowing = flowing || tube.flow_fraction > 0;
  }
  if (!flowing)
    return;  // no tube carries flow: nothing is conserved
  struct OpenEnds {
    double total = 0;
    std::vector<std::string> listed;  // "'node' fraction"
    std::optional<std::size_t> first;
  } inlets, outlets;
  std::set<std::size_t> nodes;
  for (const auto& entry : leaving)
    nodes.insert(entry.first);
  for (const auto& entry : arriving)
    nodes.insert(entry.first);
  const auto& model_nodes = result_.model.nodes();
  for (const std::size_t node : nodes) {
    const double in = arriving[node], out = leaving[node];
    const std::string& name = model_nodes[node].name;
    if (in > 0 && out > 0) {
      if (std::abs(in - out) > kTolerance)
        warn(result_.location_of_node(name),
             "flow continuity: the tubes that end at node '" + name + "' bring a flow fraction of " +
                 detail::format_number(in) + " but those that start there take " +
                 detail::format_number(out) + "; check the tubes' flow_fraction");
      continue;
    }
    OpenEnds& ends = out > 0 ? inlets : outlets;
    ends.total += out > 0 ? out : in;
    ends.listed.push_back("'" + name + "' " + detail::format_number(out > 0 ? out : in));
    if (!ends.first)
      ends.first = node;
  }
  for (const auto* ends : {&inlets, &outlets}) {
    if (ends->first && std::abs(ends->total - 1) > kTolerance) {
      warn(result_.location_of_node(model_nodes[*ends->first].name),
           std::string("flow continuity: the meter's open tube ") + (ends == &inlets ? "inlets" : "outlets") +
               " (" + join(ends->listed) + ") carry flow fractions that add up to " +
               detail::format_number(ends->total) +
               ", not 1 (the whole flow); check the tubes' flow_fraction (0.5 each for two parallel tubes)");
    }
  }
}

std::size_t Loader::node_at(const Located& value, const std::string& what) {
  const std::string name = text(value, what);
  if (const auto it = result_.named_points.find(name); it != result_.named_points.end())
    return it->second;
  if (const auto it = nodes_.find(name); it != nodes_.end())
    return it->second;
  std::vector<std::string> names;
  for (const auto& entry : nodes_)
    names.push_back(entry.first);
  for (const auto& entry : result_.named_points)
    names.push_back(entry.first);
  const std::string guess = suggestion(name, names);
  fail(value, what + ": '" + name + "' is neither a node nor a named tube point",
       guess.empty() ? "define the node or the tube point first" : "did you mean '" + guess + "'?");
}

// "casing", a node or tube point name, or {point: NAME, offset: [x, y, z]}.
Attachment Loader::attachment(const Located& value, const std::string& what) {
  Attachment out;
  if (value.node.IsMap()) {
    check_keys(value, what, {"point", "offset"}, {"point"});
    if (has(value, "offset"))
      out.offset = vector3(child(value, "offset"), what + " offset");
    const Located point = child(value, "point");
    if (text(point, what) == "casing")
      return out;  // a casing point at the global position 'offset'
    out.node = node_at(point, what);
    return out;
  }
  if (value.node.IsScalar() && value.node.Scalar() == "casing")
    return out;  // the casing at the origin
  out.node = node_at(value, what);
  return out;
}

void Loader::build_rigid_bodies() {
  for (const auto& entry : entries("rigid_bodies")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "rigid body '" + name + "'";
    check_keys(value, what, {"node", "mass", "inertia", "center_of_mass", "box", "cylinder"}, {"node"});
    RigidBody body;
    body.name = name;
    body.node = node_at(child(value, "node"), what + " node");
    if (has(value, "center_of_mass"))
      body.center_of_mass = vector3(child(value, "center_of_mass"), what + " center_of_mass");
    const int ways = int(has(value, "mass")) + int(has(value, "box")) + int(has(value, "cylinder"));
    if (has(value, "inertia") && !has(value, "mass"))
      fail(child(value, "inertia"), what + ": 'inertia' goes with 'mass'; a box or cylinder has its own",
           "remove 'inertia', or give 'mass' and 'inertia' instead of the shape");
    if (ways != 1)
      fail(value, what + " needs exactly one of 'mass' (with 'inertia'), 'box' or 'cylinder'",
           "give the mass and inertia, or a box or cylinder with a density");
    if (has(value, "mass")) {
      body.mass = positive(child(value, "mass"), what + " mass", true);
      if (has(value, "inertia")) {
        const Located inertia = child(value, "inertia");
        require_sequence(inertia, what + " inertia");
        if (inertia.node.size() == 3 && inertia.node[0].IsScalar()) {
          for (int i = 0; i < 3; ++i)
            body.inertia(i, i) = number({inertia.node[i], value.file}, what + " inertia");
        } else if (inertia.node.size() == 3) {
          for (int i = 0; i < 3; ++i)
            body.inertia.row(i) = vector3({inertia.node[i], value.file}, what + " inertia row").transpose();
        } else {
          fail(inertia, what + " inertia must be [Ixx, Iyy, Izz] or a 3x3 matrix",
               "give the inertia about the centre of mass in kg m^2");
        }
      }
    } else if (has(value, "box")) {
      const Located box = child(value, "box");
      check_keys(box, what + " box", {"size", "density"}, {"size", "density"});
      const Vector3 size = vector3(child(box, "size"), what + " box size");
      if ((size.array() <= 0).any())
        fail(child(box, "size"), what + " box sizes must be positive",
             "give the three edge lengths in metres");
      body.mass = positive(child(box, "density"), what + " box density") * size.prod();
      // Solid box: I_xx = m (b^2 + c^2) / 12, ...
      body.inertia.diagonal() << body.mass * (size.y() * size.y() + size.z() * size.z()) / 12,
          body.mass * (size.x() * size.x() + size.z() * size.z()) / 12,
          body.mass * (size.x() * size.x() + size.y() * size.y()) / 12;
    } else {
      const Located cylinder = child(value, "cylinder");
      check_keys(cylinder, what + " cylinder", {"radius", "length", "axis", "density"},
                 {"radius", "length", "density"});
      const double r = positive(child(cylinder, "radius"), what + " cylinder radius");
      const double l = positive(child(cylinder, "length"), what + " cylinder length");
      Vector3 axis = has(cylinder, "axis") ? vector3(child(cylinder, "axis"), what + " cylinder axis")
                                           : Vector3::UnitZ();
      if (axis.norm() == 0)
        fail(child(cylinder, "axis"), what + " cylinder axis is zero", "give a direction");
      axis.normalize();
      body.mass = positive(child(cylinder, "density"), what + " cylinder density") * M_PI * r * r * l;
      // Solid cylinder: I_axis = m r^2 / 2, I_transverse = m (3 r^2 + l^2) / 12.
      const double axial = body.mass * r * r / 2, transverse = body.mass * (3 * r * r + l * l) / 12;
      body.inertia = transverse * Matrix3::Identity() + (axial - transverse) * axis * axis.transpose();
    }
    at(key, [&] { return result_.model.add_rigid_body(body); });
    defined(Entity::Kind::element, name, key);
  }
}

void Loader::build_bushings() {
  for (const auto& entry : entries("bushings")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "bushing '" + name + "'";
    check_keys(value, what, {"nodes", "stiffness", "damping", "frame", "location"}, {"nodes", "stiffness"});
    const Located nodes = child(value, "nodes");
    if (!nodes.node.IsSequence() || nodes.node.size() != 2)
      fail(nodes, what + " nodes must be a list of two node or point names", "write nodes: [a, b]");
    Bushing bushing;
    bushing.name = name;
    bushing.nodes = {node_at({nodes.node[0], value.file}, what + " node"),
                     node_at({nodes.node[1], value.file}, what + " node")};
    auto matrix6 = [&](const Located& m, const std::string& label) {
      Matrix6 out = Matrix6::Zero();
      require_sequence(m, what + " " + label);
      if (m.node.size() == 6 && m.node[0].IsScalar()) {
        for (int i = 0; i < 6; ++i)
          out(i, i) = positive({m.node[i], value.file}, what + " " + label, true);
      } else if (m.node.size() == 6) {
        for (int i = 0; i < 6; ++i) {
          const Located row{m.node[i], value.file};
          if (!row.node.IsSequence() || row.node.size() != 6)
            fail(row, what + " " + label + " row must have six numbers", "give a 6x6 matrix as six rows");
          for (int j = 0; j < 6; ++j)
            out(i, j) = number({row.node[j], value.file}, what + " " + label);
        }
      } else {
        fail(m, what + " " + label + " must be six diagonal values or a 6x6 matrix",
             "give [kx, ky, kz, krx, kry, krz] in N/m and N m/rad");
      }
      return out;
    };
    bushing.stiffness = matrix6(child(value, "stiffness"), "stiffness");
    if (has(value, "damping"))
      bushing.damping = matrix6(child(value, "damping"), "damping");
    if (has(value, "frame")) {
      const Located frame = child(value, "frame");
      if (!frame.node.IsSequence() || frame.node.size() != 3)
        fail(frame, what + " frame must be three axis vectors", "give [[x axis], [y axis], [z axis]]");
      for (int i = 0; i < 3; ++i)
        bushing.frame.col(i) = vector3({frame.node[i], value.file}, what + " frame axis");
    }
    if (has(value, "location"))
      bushing.location = vector3(child(value, "location"), what + " location");
    at(key, [&] { return result_.model.add_bushing(bushing); });
    defined(Entity::Kind::element, name, key);
  }
}

void Loader::build_rigid_links() {
  for (const auto& entry : entries("rigid_links")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "rigid link '" + name + "'";
    check_keys(value, what, {"master", "slave"}, {"master", "slave"});
    const RigidLink link{name, node_at(child(value, "master"), what + " master"),
                         node_at(child(value, "slave"), what + " slave")};
    at(key, [&] { return result_.model.add_rigid_link(link); });
    defined(Entity::Kind::element, name, key);
  }
}

void Loader::build_supports() {
  static const std::vector<std::string> directions{"ux", "uy", "uz", "rx", "ry", "rz"};
  for (const auto& entry : entries("supports")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::size_t node = node_at(key, "support");
    if (value.node.IsScalar() && value.node.Scalar() == "all") {
      result_.model.fix(node);
      continue;
    }
    require_sequence(value, "support of '" + key.node.Scalar() + "'");
    if (value.node.size() == 0)
      fail(value, "the support of '" + key.node.Scalar() + "' lists no direction",
           "list the fixed directions (ux, uy, uz, rx, ry, rz) or write 'all'");
    std::vector<Direction> fixed;
    for (const auto& d : value.node) {
      const Located item{d, value.file};
      const std::string name = text(item, "a direction");
      const auto it = std::find(directions.begin(), directions.end(), name);
      if (it == directions.end()) {
        const std::string guess = suggestion(name, directions);
        fail(item, "unknown direction '" + name + "'",
             guess.empty() ? "use ux, uy, uz, rx, ry, rz or 'all'" : "did you mean '" + guess + "'?");
      }
      fixed.push_back(static_cast<Direction>(it - directions.begin()));
    }
    result_.model.fix(node, fixed);
  }
}

void Loader::build_casing() {
  for (const Located& doc : documents_) {
    if (!has(doc, "casing"))
      continue;
    const Located casing = child(doc, "casing");
    check_keys(casing, "casing", {"reference_point", "attach"});
    if (has(casing, "reference_point"))
      result_.model.set_casing_reference(vector3(child(casing, "reference_point"), "casing reference_point"));
    if (has(casing, "attach")) {
      const Located attach = child(casing, "attach");
      require_sequence(attach, "casing attach");
      for (const auto& item : attach.node)
        result_.model.attach_to_casing(node_at({item, doc.file}, "casing attach"));
    }
  }
}

void Loader::build_transducers() {
  for (const auto& entry : entries("actuators")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "actuator '" + name + "'";
    check_keys(value, what, {"between", "direction"}, {"between", "direction"});
    const Located between = child(value, "between");
    if (!between.node.IsSequence() || between.node.size() != 2)
      fail(between, what + " between must be two points", "write between: [tube.point, casing]");
    const Actuator actuator{name, attachment({between.node[0], value.file}, what),
                            attachment({between.node[1], value.file}, what),
                            vector3(child(value, "direction"), what + " direction")};
    at(key, [&] { return result_.model.add_actuator(actuator); });
    defined(Entity::Kind::actuator, name, key);
  }
  for (const auto& entry : entries("sensors")) {
    const Located& key = entry.first;
    const Located& value = entry.second;
    const std::string name = key.node.Scalar();
    const std::string what = "sensor '" + name + "'";
    check_keys(value, what, {"relative", "acceleration", "direction"}, {"direction"});
    Sensor sensor;
    sensor.name = name;
    sensor.direction = vector3(child(value, "direction"), what + " direction");
    if (has(value, "relative") == has(value, "acceleration"))
      fail(value, what + " needs exactly one of 'relative' and 'acceleration'",
           "give relative: [point, reference] or acceleration: point");
    if (has(value, "relative")) {
      const Located relative = child(value, "relative");
      if (!relative.node.IsSequence() || relative.node.size() != 2)
        fail(relative, what + " relative must be two points", "write relative: [tube.point, casing]");
      sensor.point = attachment({relative.node[0], value.file}, what);
      sensor.reference = attachment({relative.node[1], value.file}, what);
    } else {
      sensor.kind = Sensor::Kind::absolute_acceleration;
      sensor.point = attachment(child(value, "acceleration"), what);
    }
    at(key, [&] { return result_.model.add_sensor(sensor); });
    defined(Entity::Kind::sensor, name, key);
  }
  for (const char* kind : {"inputs", "outputs"}) {
    for (const auto& entry : entries(kind)) {
      const Located& key = entry.first;
      const Located& value = entry.second;
      const std::string name = key.node.Scalar();
      require_map(value, std::string(kind) + " '" + name + "'");
      Combination combination{name, {}};
      for (const auto& term : value.node) {
        combination.terms.push_back({term.first.Scalar(), number({term.second, value.file},
                                                                 "weight of '" + term.first.Scalar() + "'")});
      }
      at(key, [&] {
        return std::string(kind) == "inputs" ? result_.model.add_input(combination)
                                             : result_.model.add_output(combination);
      });
      defined(std::string(kind) == "inputs" ? Entity::Kind::input : Entity::Kind::output, name, key);
    }
  }
}

void Loader::build_damping_and_operating_point() {
  for (const Located& doc : documents_) {
    if (has(doc, "damping")) {
      const Located damping = child(doc, "damping");
      check_keys(damping, "damping", {"rayleigh", "modal"});
      if (has(damping, "rayleigh")) {
        const Located r = child(damping, "rayleigh");
        check_keys(r, "damping rayleigh", {"alpha", "beta"});
        at(r, [&] {
          result_.model.set_rayleigh_damping(
              has(r, "alpha") ? positive(child(r, "alpha"), "rayleigh alpha", true) : 0.0,
              has(r, "beta") ? positive(child(r, "beta"), "rayleigh beta", true) : 0.0);
          return 0;
        });
      }
      if (has(damping, "modal")) {
        const Located m = child(damping, "modal");
        check_keys(m, "damping modal", {"Q", "zeta"});
        if (has(m, "Q") == has(m, "zeta"))
          fail(m, "modal damping needs exactly one of Q and zeta", "give Q (e.g. 1000) or zeta (e.g. 5e-4)");
        if (has(m, "Q"))
          result_.modal_damping.quality_factor = positive(child(m, "Q"), "modal Q");
        if (has(m, "zeta"))
          result_.modal_damping.damping_ratio = positive(child(m, "zeta"), "modal zeta");
      }
    }
    if (has(doc, "fluid_forces")) {
      // The steady fluid forces' model (FluidForceModel): combined (the default) or the
      // conventional theory, for comparison (docs/formulation.md).
      const Located forces = child(doc, "fluid_forces");
      const std::string name = text(forces, "fluid_forces");
      if (name == "combined") {
        result_.assembly.fluid_forces = FluidForceModel::combined;
      } else if (name == "conventional") {
        result_.assembly.fluid_forces = FluidForceModel::conventional;
      } else {
        fail(forces, "fluid_forces '" + name + "' is not a fluid-force model",
             "give combined (the steady axial force of the fluid load, the default) or conventional (without "
             "it, for comparison only)");
      }
    }
    if (has(doc, "operating_point")) {
      const Located op = child(doc, "operating_point");
      check_keys(op, "operating_point", {"mass_flow", "pressure"});
      if (has(op, "mass_flow"))
        result_.operating_point.mass_flow = number(child(op, "mass_flow"), "operating_point mass_flow");
      if (has(op, "pressure"))
        result_.operating_point.pressure = number(child(op, "pressure"), "operating_point pressure");
    }
  }
  // Without an explicit pressure the operating point takes the fluids' (all must agree).
  bool explicit_pressure = false;
  for (const Located& doc : documents_)
    explicit_pressure =
        explicit_pressure || (has(doc, "operating_point") && has(child(doc, "operating_point"), "pressure"));
  if (!explicit_pressure && !result_.model.fluids().empty()) {
    const auto& fluids = result_.model.fluids();
    for (const Fluid& fluid : fluids) {
      if (fluid.pressure != fluids.front().pressure) {
        throw InputFileError(result_.location_of_node(""),
                             "fluids '" + fluids.front().name + "' and '" + fluid.name +
                                 "' have different pressures and the operating point gives none",
                             "give operating_point: {pressure: ...}; the pressure matrix Np is per pascal of "
                             "one uniform pressure");
      }
    }
    result_.operating_point.pressure = fluids.front().pressure;
  }
  if (result_.modal_damping.quality_factor && result_.modal_damping.damping_ratio) {
    throw InputFileError(result_.location_of_node(""),
                         "modal damping gives both Q and zeta (in different files)", "keep one of them");
  }
}

// `drive: NAME`: the input or actuator that drives the meter's actuation mode (--mode drive).
void Loader::build_drive() {
  std::vector<std::string> names;
  for (const Actuator& actuator : result_.model.actuators())
    names.push_back(actuator.name);
  for (const Combination& input : result_.model.inputs())
    names.push_back(input.name);
  for (const Located& doc : documents_) {
    if (!has(doc, "drive"))
      continue;
    const Located value = child(doc, "drive");
    const std::string name = text(value, "drive");
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      const std::string guess = suggestion(name, names);
      fail(value, "drive '" + name + "' is not an actuator or input of the model",
           guess.empty()
               ? (names.empty() ? std::string("define the actuator first") : "name one of " + join(names))
               : "did you mean '" + guess + "'?");
    }
    if (!result_.drive.empty())
      fail(value, "a second drive '" + name + "' (the first is '" + result_.drive + "')",
           "name one drive, in one of the files");
    result_.drive = name;
  }
}

ModelFile Loader::load(const std::string& text, const std::string& file) {
  std::vector<std::string> stack;
  bytes_read_ = text.size();
  read_document(text, file, stack);
  build_parameters();
  build_materials();
  build_sections();
  build_fluids();
  build_nodes();
  build_tubes();
  build_elements();
  check_flow_continuity();
  build_rigid_bodies();
  build_bushings();
  build_rigid_links();
  build_supports();
  build_casing();
  build_transducers();
  build_damping_and_operating_point();
  build_drive();
  if (result_.model.nodes().empty()) {
    throw InputFileError({file, 1, 1}, "the model has no nodes", "define nodes, elements or tube paths");
  }
  return std::move(result_);
}

}  // namespace

ModelFile parse_model_text(const std::string& text, const std::string& name, const LoadOptions& options) {
  if (text.size() > options.max_file_size) {
    throw InputFileError(
        {name, 1, 1},
        "the model text is " + std::to_string(text.size()) + " bytes, more than the limit of " +
            std::to_string(options.max_file_size),
        "a model file describes geometry, not meshes: use tube paths with max_element_length");
  }
  Loader loader(options);
  return loader.load(text, name);
}

ModelFile load_model_file(const std::string& path, const LoadOptions& options) {
  const std::string source = read_file(path, {path, 1, 1}, options.max_file_size);
  Loader loader(options);
  return loader.load(source, path);
}

}  // namespace cmfm
