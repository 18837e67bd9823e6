#include "core/config/yaml_reader.h"

#include <cmath>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace balins::config {

namespace detail {

struct DocumentState {
  std::string source;
  YAML::Node root;
  std::set<std::string> consumed;  // full key paths read by an accessor
};

struct NodeRef {
  YAML::Node node;
};

}  // namespace detail

namespace {

using detail::DocumentState;
using detail::NodeRef;

std::string joinPath(const std::string& base, const std::string& key) {
  return base.empty() ? key : base + "." + key;
}

int lineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

[[noreturn]] void throwAt(const std::string& source, int line, const std::string& msg) {
  std::ostringstream os;
  os << source;
  if (line > 0) os << ":" << line;
  os << ": " << msg;
  throw ConfigError(os.str());
}

std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list of " + std::to_string(n.size()) + " elements";
    case YAML::NodeType::Map: return "a mapping";
    default: return "nothing";
  }
}

// The key name whose presence (with a 4-vector) signals a quaternion written
// without its component order.
bool looksLikeBareQuaternion(const YAML::Node& n) {
  if (!n.IsSequence() || n.size() != 4) return false;
  for (const auto& e : n) {
    if (!e.IsScalar()) return false;
  }
  return true;
}

}  // namespace

// ---------------------------------------------------------------- YamlDocument

YamlDocument::YamlDocument(std::shared_ptr<DocumentState> state) : state_(std::move(state)) {}

YamlDocument YamlDocument::loadFile(const std::string& path) {
  auto state = std::make_shared<DocumentState>();
  state->source = path;
  try {
    state->root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throwAt(path, 0, "cannot open the configuration file");
  } catch (const YAML::Exception& e) {
    throwAt(path, e.mark.line >= 0 ? e.mark.line + 1 : 0, "YAML syntax error: " + e.msg);
  }
  return YamlDocument(state);
}

YamlDocument YamlDocument::parse(const std::string& text, const std::string& source_name) {
  auto state = std::make_shared<DocumentState>();
  state->source = source_name;
  try {
    state->root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throwAt(source_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "YAML syntax error: " + e.msg);
  }
  return YamlDocument(state);
}

YamlMap YamlDocument::root() const {
  auto ref = std::make_shared<NodeRef>();
  if (state_->root.IsNull()) {
    ref->node = YAML::Node(YAML::NodeType::Map);
  } else if (!state_->root.IsMap()) {
    throwAt(state_->source, lineOf(state_->root),
            "the document must be a mapping of keys, found " + describe(state_->root));
  } else {
    ref->node = state_->root;
  }
  return YamlMap(state_, ref, "");
}

const std::string& YamlDocument::sourceName() const { return state_->source; }

namespace {

bool everyKey(const std::string&) { return true; }

// keep(key) == false skips a key of this level (used at the top level only).
template <class Keep>
void collectUnconsumed(const DocumentState& st, const YAML::Node& map, const std::string& path,
                       std::vector<std::string>& out, const Keep& keep) {
  std::vector<std::string> read_here;
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    if (st.consumed.count(joinPath(path, key))) read_here.push_back(key);
  }
  for (const auto& kv : map) {
    const std::string key = kv.first.Scalar();
    const std::string full = joinPath(path, key);
    if (!keep(key)) continue;
    if (!st.consumed.count(full)) {
      std::ostringstream os;
      os << st.source << ":" << lineOf(kv.first) << ": unknown key '" << full << "'";
      if (!read_here.empty()) {
        os << " (keys read at this level:";
        for (const auto& k : read_here) os << " " << k;
        os << ")";
      }
      out.push_back(os.str());
      continue;
    }
    const YAML::Node& value = kv.second;
    if (value.IsMap()) {
      collectUnconsumed(st, value, full, out, everyKey);
    } else if (value.IsSequence()) {
      for (std::size_t i = 0; i < value.size(); ++i) {
        if (value[i].IsMap()) {
          collectUnconsumed(st, value[i], full + "[" + std::to_string(i) + "]", out, everyKey);
        }
      }
    }
  }
}

}  // namespace

template <class Keep>
void YamlDocument::requireConsumed(const Keep& keep) const {
  if (!state_->root.IsMap()) return;
  std::vector<std::string> errors;
  collectUnconsumed(*state_, state_->root, "", errors, keep);
  if (errors.empty()) return;
  std::string msg = errors.front();
  for (std::size_t i = 1; i < errors.size(); ++i) msg += "\n" + errors[i];
  throw ConfigError(msg);
}

void YamlDocument::requireAllConsumed() const { requireConsumed(everyKey); }

void YamlDocument::requireAllConsumedUnder(const std::string& top_level_key) const {
  requireConsumed([&](const std::string& key) { return key == top_level_key; });
}

void YamlDocument::requireAllConsumedExcept(const std::string& top_level_key) const {
  requireConsumed([&](const std::string& key) { return key != top_level_key; });
}

// --------------------------------------------------------------------- YamlMap

YamlMap::YamlMap(std::shared_ptr<DocumentState> state, std::shared_ptr<const NodeRef> node,
                 std::string path)
    : state_(std::move(state)), node_(std::move(node)), path_(std::move(path)) {}

const std::string& YamlMap::path() const { return path_; }
std::string YamlMap::keyPath(const std::string& key) const { return joinPath(path_, key); }

bool YamlMap::has(const std::string& key) const {
  return static_cast<bool>(node_->node[key]);
}

std::vector<std::string> YamlMap::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_->node) out.push_back(kv.first.Scalar());
  return out;
}

void YamlMap::fail(const std::string& key, const std::string& message) const {
  int line = lineOf(node_->node);
  for (const auto& kv : node_->node) {
    if (kv.first.Scalar() == key) line = lineOf(kv.first);
  }
  throwAt(state_->source, line, "key '" + keyPath(key) + "': " + message);
}

namespace {

// Fetches `key` of `map` (marking it consumed) or throws when it is missing.
YAML::Node fetch(const YamlMap& self, const YAML::Node& map, DocumentState& st, const std::string& key) {
  const YAML::Node n = map[key];
  if (!n) self.fail(key, "required key is missing");
  st.consumed.insert(self.keyPath(key));
  return n;
}

double scalarToDouble(const YamlMap& self, const std::string& key, const YAML::Node& n,
                      const std::string& what) {
  if (!n.IsScalar()) self.fail(key, "expected " + what + ", found " + describe(n));
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) self.fail(key, "expected " + what + ", found " + describe(n));
  if (!std::isfinite(v)) self.fail(key, "expected a finite " + what + ", found " + describe(n));
  return v;
}

}  // namespace

double YamlMap::getDouble(const std::string& key) const {
  return scalarToDouble(*this, key, fetch(*this, node_->node, *state_, key), "a number");
}

double YamlMap::getDouble(const std::string& key, double fallback) const {
  return has(key) ? getDouble(key) : fallback;
}

int YamlMap::getInt(const std::string& key) const {
  const YAML::Node n = fetch(*this, node_->node, *state_, key);
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
    fail(key, "expected an integer, found " + describe(n));
  }
  return v;
}

int YamlMap::getInt(const std::string& key, int fallback) const {
  return has(key) ? getInt(key) : fallback;
}

bool YamlMap::getBool(const std::string& key) const {
  const YAML::Node n = fetch(*this, node_->node, *state_, key);
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    fail(key, "expected true or false, found " + describe(n));
  }
  return v;
}

bool YamlMap::getBool(const std::string& key, bool fallback) const {
  return has(key) ? getBool(key) : fallback;
}

std::string YamlMap::getString(const std::string& key) const {
  const YAML::Node n = fetch(*this, node_->node, *state_, key);
  if (!n.IsScalar()) fail(key, "expected a string, found " + describe(n));
  return n.Scalar();
}

std::string YamlMap::getString(const std::string& key, const std::string& fallback) const {
  return has(key) ? getString(key) : fallback;
}

std::vector<double> YamlMap::getDoubles(const std::string& key, std::size_t expected_size) const {
  const YAML::Node n = fetch(*this, node_->node, *state_, key);
  if (!n.IsSequence()) fail(key, "expected a list of numbers, found " + describe(n));
  if (expected_size != 0 && n.size() != expected_size) {
    fail(key, "expected a list of " + std::to_string(expected_size) + " numbers, found " + describe(n));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.push_back(scalarToDouble(*this, key, n[i], "a number at element " + std::to_string(i)));
  }
  return out;
}

Eigen::Vector3d YamlMap::getVector3(const std::string& key) const {
  const auto v = getDoubles(key, 3);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

Eigen::Vector3d YamlMap::getVector3(const std::string& key, const Eigen::Vector3d& fallback) const {
  return has(key) ? getVector3(key) : fallback;
}

YamlMap YamlMap::getMap(const std::string& key) const {
  const YAML::Node n = fetch(*this, node_->node, *state_, key);
  if (!n.IsMap()) {
    if (looksLikeBareQuaternion(n)) {
      fail(key, "found a bare 4-vector; rotations must name their order: "
                "{q_wxyz: [w, x, y, z]} or {R: [9 values, row-major]}");
    }
    fail(key, "expected a mapping of keys, found " + describe(n));
  }
  auto ref = std::make_shared<NodeRef>();
  ref->node = n;
  return YamlMap(state_, ref, keyPath(key));
}

YamlMap YamlMap::getMapOrEmpty(const std::string& key) const {
  if (has(key)) return getMap(key);
  auto ref = std::make_shared<NodeRef>();
  ref->node = YAML::Node(YAML::NodeType::Map);
  return YamlMap(state_, ref, keyPath(key));
}

std::vector<YamlMap> YamlMap::getMapList(const std::string& key) const {
  const YAML::Node n = fetch(*this, node_->node, *state_, key);
  if (!n.IsSequence()) fail(key, "expected a list of mappings, found " + describe(n));
  std::vector<YamlMap> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsMap()) {
      fail(key, "element " + std::to_string(i) + ": expected a mapping, found " + describe(n[i]));
    }
    auto ref = std::make_shared<NodeRef>();
    ref->node = n[i];
    out.push_back(YamlMap(state_, ref, keyPath(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

bool YamlMap::hasRotation() const { return has("q_wxyz") || has("R"); }

Eigen::Quaterniond YamlMap::readRotation() const {
  const bool has_q = has("q_wxyz");
  const bool has_r = has("R");
  // A tolerance of 1e-3 accepts values written with 4+ significant digits
  // and still rejects anything that is not meant to be a rotation.
  constexpr double kTol = 1e-3;
  if (has_q && has_r) fail("q_wxyz", "give either q_wxyz or R, not both");
  for (const char* bad : {"q", "quaternion", "q_xyzw", "rotation"}) {
    if (has(bad) && !has_q && !has_r) {
      fail(bad, "rotations must be written as q_wxyz: [w, x, y, z] or R: [9 values, row-major]");
    }
  }
  if (has_q) {
    const auto v = getDoubles("q_wxyz", 4);
    Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
    if (std::abs(q.norm() - 1.0) > kTol) {
      fail("q_wxyz", "quaternion norm is " + std::to_string(q.norm()) + ", expected 1");
    }
    return q.normalized();
  }
  if (has_r) {
    const auto v = getDoubles("R", 9);
    Eigen::Matrix3d R;
    R << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
    const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (ortho > kTol || R.determinant() < 0.0) {
      fail("R", "not a rotation matrix (|R^T R - I|max = " + std::to_string(ortho) +
                    ", det = " + std::to_string(R.determinant()) + ")");
    }
    // Project onto SO(3) through the quaternion (normalization).
    return Eigen::Quaterniond(R).normalized();
  }
  fail("q_wxyz", "missing rotation: write q_wxyz: [w, x, y, z] or R: [9 values, row-major]");
}

Eigen::Quaterniond YamlMap::getRotation(const std::string& key) const {
  return getMap(key).readRotation();
}

Eigen::Quaterniond YamlMap::getRotation(const std::string& key, const Eigen::Quaterniond& fallback) const {
  return has(key) ? getRotation(key) : fallback;
}

}  // namespace balins::config
